# Checks that the cost model prices a ray slot at the state the RTL's slot holds: the bits of
# every per-slot register of leapcast_ray_sched (each `logic [hi:lo] name_q [Slots];`), divided
# by 8, must equal memory_cost.slot_bytes in the hardware JSON. A new slot register changes the
# sum, so the JSON has to follow it; a declaration this script cannot read fails the test rather
# than being left out.
# Usage: cmake -DSCHED=<leapcast_ray_sched.sv> -DJSON=<leapcast_hw.json> -P slot_bits.cmake
file(STRINGS "${SCHED}" lines REGEX "\\[Slots\\]")
set(bits 0)
set(regs 0)
foreach(line IN LISTS lines)
  # Combinational per-slot values (_d, _eff, ...) and functions of the slots hold no state.
  if(NOT line MATCHES "^[ \t]*logic[ \t]" OR NOT line MATCHES "_q[ \t]*\\[Slots\\]")
    continue()
  endif()
  if(line MATCHES "^[ \t]*logic[ \t]+([A-Za-z0-9_]+_q)[ \t]*\\[Slots\\];")
    set(width 1)
    set(name "${CMAKE_MATCH_1}")
  elseif(line MATCHES "^[ \t]*logic[ \t]*\\[([0-9*+ -]+):([0-9*+ -]+)\\][ \t]*([A-Za-z0-9_]+_q)[ \t]*\\[Slots\\];")
    math(EXPR width "(${CMAKE_MATCH_1}) - (${CMAKE_MATCH_2}) + 1")
    set(name "${CMAKE_MATCH_3}")
  else()
    message(FATAL_ERROR "rtl_slot_bits: cannot read the width of this slot register "
                        "(one `logic [hi:lo] name_q [Slots];` a line, numbers only):\n${line}")
  endif()
  math(EXPR bits "${bits} + ${width}")
  math(EXPR regs "${regs} + 1")
endforeach()
if(regs EQUAL 0)
  message(FATAL_ERROR "rtl_slot_bits: no slot registers found in ${SCHED}")
endif()

file(READ "${JSON}" json)
string(JSON slot_bytes GET "${json}" memory_cost slot_bytes value)
# slot_bytes may be fractional (x.5, ...); compare in eighths without floating point.
math(EXPR whole "${bits} / 8")
math(EXPR rest "${bits} % 8")
if(rest EQUAL 0)
  set(expected "${whole}.0")
else()
  math(EXPR frac "${rest} * 125")
  set(expected "${whole}.${frac}")
endif()
set(got_trim "${slot_bytes}")
if(NOT got_trim MATCHES "\\.")
  string(APPEND got_trim ".0")
endif()
string(REGEX REPLACE "0+$" "" got_trim "${got_trim}")
string(REGEX REPLACE "0+$" "" expected_trim "${expected}")
string(REGEX REPLACE "\\.$" ".0" got_trim "${got_trim}")
string(REGEX REPLACE "\\.$" ".0" expected_trim "${expected_trim}")
if(NOT got_trim STREQUAL expected_trim)
  message(FATAL_ERROR "rtl_slot_bits: leapcast_ray_sched's ${regs} slot registers hold ${bits} "
                      "bits (${expected_trim} B) a slot, but memory_cost.slot_bytes in ${JSON} is "
                      "${slot_bytes}: set it to ${expected_trim}")
endif()
message(STATUS "rtl_slot_bits: ${regs} slot registers, ${bits} bits = ${slot_bytes} B a slot")
