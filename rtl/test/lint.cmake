# Runs verilator --lint-only -Wall with every module of SOURCES as the top in turn, so that each
# file is linted on its own and inside its users. Fails on the first warning.
# Usage: cmake -DVERILATOR=<verilator_bin> -DINCLUDE_DIRS=<dir;dir> -DSOURCES=<a.vlt;pkg.sv;...>
#        -P lint.cmake   (INCLUDE_DIRS hold the generated leapcast_hw_params.svh and
#        leapcast_assert.svh)
set(tops "")
foreach(src IN LISTS SOURCES)
  if(src MATCHES "\\.sv$")
    file(READ "${src}" text)
    string(REGEX MATCH "(^|\n)module[ \t\n]+([A-Za-z0-9_]+)" found "${text}")
    if(found)
      list(APPEND tops "${CMAKE_MATCH_2}")
    endif()
  endif()
endforeach()
set(include_flags "")
foreach(dir IN LISTS INCLUDE_DIRS)
  list(APPEND include_flags "-I${dir}")
endforeach()
list(LENGTH tops n)
if(n EQUAL 0)
  message(FATAL_ERROR "rtl_lint: no modules found in ${SOURCES}")
endif()
foreach(top IN LISTS tops)
  execute_process(COMMAND ${VERILATOR} --lint-only -Wall ${include_flags} --top-module ${top}
                          ${SOURCES}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "rtl_lint: ${top} is not lint-clean:\n${out}")
  endif()
  message(STATUS "rtl_lint: ${top} clean")
endforeach()
message(STATUS "rtl_lint: ${n} modules lint-clean")
