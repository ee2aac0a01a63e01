# Checks that the cost model prices the miss slots (cache_miss_slots) at what the RTL holds for
# them. leapcast_ray_sched keeps a parked ray's miss state in its ray slot (need_q, park_q and
# hold_q, each `[Slots]`, so rtl_slot_bits prices them) and bounds the parked slots by comparing
# their count n_parked with the setting cache_miss_slots_i: memory_cost.miss_count_bits must be
# the width of both. A per-miss table (a register array sized by a miss-slot count) in the
# scheduler, the brick cache or the frame top fails the test, since the cost model would then
# need a price per miss slot again.
# Usage: cmake -DRTL_DIR=<rtl> -DJSON=<leapcast_hw.json> -P miss_bits.cmake
set(sched "${RTL_DIR}/leapcast_ray_sched.sv")
file(READ "${JSON}" json)
string(JSON want GET "${json}" memory_cost miss_count_bits value)
string(REGEX REPLACE "\\.0*$" "" want "${want}")

function(_miss_width out file regex what)
  file(STRINGS "${file}" hit REGEX "${regex}")
  list(LENGTH hit n)
  if(NOT n EQUAL 1)
    message(FATAL_ERROR "rtl_miss_bits: expected one declaration of ${what} in ${file}, found ${n}")
  endif()
  if(NOT hit MATCHES "logic[ \t]*\\[([0-9]+):([0-9]+)\\]")
    message(FATAL_ERROR "rtl_miss_bits: cannot read the width of ${what}:\n${hit}")
  endif()
  math(EXPR w "${CMAKE_MATCH_1} - ${CMAKE_MATCH_2} + 1")
  set(${out} ${w} PARENT_SCOPE)
endfunction()

_miss_width(w_in "${sched}" "^[ \t]*input[ \t]+logic[ \t]*\\[[0-9]+:[0-9]+\\][ \t]*cache_miss_slots_i"
            "the input cache_miss_slots_i")
_miss_width(w_cnt "${sched}" "^[ \t]*logic[ \t]*\\[[0-9]+:[0-9]+\\][ \t]*n_parked[ \t]*;"
            "the count n_parked")
foreach(w IN ITEMS ${w_in} ${w_cnt})
  if(NOT w EQUAL want)
    message(FATAL_ERROR "rtl_miss_bits: leapcast_ray_sched bounds its parked slots with "
                        "${w_in}-bit cache_miss_slots_i and ${w_cnt}-bit n_parked, but "
                        "memory_cost.miss_count_bits in ${JSON} is ${want}")
  endif()
endforeach()

# The miss state must stay per ray slot, where rtl_slot_bits counts it.
foreach(reg IN ITEMS need_q park_q hold_q)
  file(STRINGS "${sched}" hit REGEX "^[ \t]*logic[ \t].*[ \t]${reg}[ \t]*\\[Slots\\];")
  if(NOT hit)
    message(FATAL_ERROR "rtl_miss_bits: ${reg} is no longer a per-slot register "
                        "(`logic ... ${reg} [Slots];`) of leapcast_ray_sched: say where the miss "
                        "state lives and price it in memory_cost")
  endif()
endforeach()

# No register array sized by a miss-slot count.
foreach(f IN ITEMS leapcast_ray_sched.sv leapcast_brick_cache.sv leapcast_frame_top.sv)
  file(STRINGS "${RTL_DIR}/${f}" hit REGEX "^[ \t]*logic[ \t].*\\[[^]]*([Mm]iss|MISS)[^]]*\\][ \t]*;")
  if(hit)
    message(FATAL_ERROR "rtl_miss_bits: ${f} declares state sized by the miss slots, which "
                        "memory_cost.miss_count_bits does not price:\n${hit}")
  endif()
endforeach()
message(STATUS "rtl_miss_bits: no per-miss table; the bound is ${want} bits a pipeline")
