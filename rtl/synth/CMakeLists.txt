# Synthesis with the pinned WebAssembly Yosys (npm @yowasp/yosys, see docs/synthesis.md): every
# unit of LEAPCAST_SYNTH_TEST_UNITS must synthesize and reproduce the committed results.json.
find_program(LEAPCAST_NODE node)
if(NOT LEAPCAST_NODE)
  message(STATUS "leapcast: node not found, no synthesis tests (Debian package nodejs)")
  return()
endif()

set(LEAPCAST_YOSYS_PREFIX "${CMAKE_BINARY_DIR}/_yosys" CACHE PATH
    "npm prefix that holds @yowasp/yosys (installed there by rtl/synth/setup.sh)")
# The generated constants, the assertion macros (read only outside SYNTHESIS, present so an
# include always resolves) and every synthesizable file; leapcast_latency_check is simulation-only.
set(synth_sources "${LEAPCAST_HW_SV_INCLUDE_DIR}/leapcast_hw_params.svh"
    "${PROJECT_SOURCE_DIR}/rtl/leapcast_assert.svh" ${LEAPCAST_SYNTH_SOURCES})
list(FILTER synth_sources EXCLUDE REGEX "leapcast_latency_check\\.sv$")
list(JOIN synth_sources "," synth_sources_arg)
# The report also reads the ray scheduler and its brick cache (LEAPCAST_SYNTH_REPORT_UNITS).
set(report_sources "${LEAPCAST_HW_SV_INCLUDE_DIR}/leapcast_hw_params.svh"
    "${PROJECT_SOURCE_DIR}/rtl/leapcast_assert.svh" ${LEAPCAST_SYNTH_REPORT_SOURCES})
list(FILTER report_sources EXCLUDE REGEX "leapcast_latency_check\\.sv$")
list(JOIN report_sources "," report_sources_arg)
set(results "${CMAKE_CURRENT_SOURCE_DIR}/results.json")
set(synth_cmd ${LEAPCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/synth.mjs
    --prefix ${LEAPCAST_YOSYS_PREFIX} --sources ${synth_sources_arg} --results ${results})
set(report_cmd ${LEAPCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/synth.mjs
    --prefix ${LEAPCAST_YOSYS_PREFIX} --sources ${report_sources_arg} --results ${results})

# Installs the pinned Yosys once per build tree; quick when it is there.
add_test(NAME synth_setup
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/setup.sh ${LEAPCAST_YOSYS_PREFIX})
set_tests_properties(synth_setup PROPERTIES LABELS synth FIXTURES_SETUP yosys)

# One test per unit, so that CTest runs them in parallel; the pipe top takes the longest.
foreach(unit IN LISTS LEAPCAST_SYNTH_TEST_UNITS)
  add_test(NAME synth_${unit} COMMAND ${synth_cmd} check ${unit})
  set_tests_properties(synth_${unit} PROPERTIES LABELS synth FIXTURES_REQUIRED yosys
                       TIMEOUT 1500)
endforeach()

# Regenerates results.json (generic and ECP5 synthesis of every unit, about 10 CPU minutes; with
# -DLEAPCAST_SYNTH_RAY_SCHED=ON the ray scheduler too, whose ECP5 run has not been tried).
add_custom_target(synth_report
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/setup.sh ${LEAPCAST_YOSYS_PREFIX}
    COMMAND ${report_cmd} report ${LEAPCAST_SYNTH_REPORT_UNITS}
    COMMENT "Synthesizing every RTL unit into rtl/synth/results.json"
    VERBATIM USES_TERMINAL)
