# cmake -P script behind the install_host_app test (examples/CMakeLists.txt).
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    string(JOIN " " cmd ${ARGN})
    message(FATAL_ERROR "install_host_app: '${cmd}' failed (${rc})")
  endif()
endfunction()

# The top README shows host_app/main.cpp in full as the API example; it must be the real one.
file(READ ${EXAMPLE_DIR}/main.cpp source)
file(READ ${README} readme)
string(FIND "${readme}" "${source}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "install_host_app: README.md does not show examples/host_app/main.cpp as it is")
endif()

file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# Only the public headers: the Renderer API and its types, nothing of a backend's internals.
file(GLOB_RECURSE headers RELATIVE ${prefix}/include ${prefix}/include/*)
list(SORT headers)
string(JOIN " " listed ${headers})
message(STATUS "installed headers: ${listed}")
foreach(h IN LISTS headers)
  if(NOT h MATCHES "^leapcast/[a-z_]+\\.hpp$")
    message(FATAL_ERROR "install_host_app: internal header installed: ${h}")
  endif()
endforeach()

# CMAKE_FIND_USE_PACKAGE_REGISTRY=OFF and the explicit prefix: the example must find the install.
run(${CMAKE_COMMAND} -S ${EXAMPLE_DIR} -B ${WORK_DIR}/build -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_CXX_COMPILER=${CXX} "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
file(STRINGS ${WORK_DIR}/build/CMakeCache.txt found REGEX "^leapcast_DIR:")
if(NOT found MATCHES "${prefix}/")
  message(FATAL_ERROR "install_host_app: the example found '${found}', not the install in ${prefix}")
endif()
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)

# The package says whether it has the hardware backends; the program lists what it rendered with.
execute_process(COMMAND ${WORK_DIR}/build/host_app RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install_host_app: host_app failed (${rc})")
endif()
if((EXPECT_HW AND NOT out MATCHES " rtl ") OR NOT out MATCHES " exact ")
  message(FATAL_ERROR "install_host_app: host_app did not render with every backend")
endif()

# The installed Python module, when the build has one, imports from the prefix alone.
if(PYTHON)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/${PYTHON_DIR}
    ${PYTHON} -c "import leapcast; assert leapcast.__file__.startswith('${prefix}/'); print('python:', leapcast.__file__, leapcast.backends())"
    RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install_host_app: the installed Python module does not import")
  endif()
endif()

# The installed program prices the sweep's logic with its own copy of the synthesis results,
# not with a path into the source tree it was built from.
run(${prefix}/bin/leapcast hwsweep plan --grid pipelines=1 --results ${WORK_DIR}/sweep
    --prep-dir ${WORK_DIR}/sweep-prep --quiet -o ${WORK_DIR}/jobs.txt)
file(READ ${WORK_DIR}/jobs.txt jobs)
if(NOT jobs MATCHES "--synth ${prefix}/share/leapcast/synth_results.json")
  message(FATAL_ERROR "install_host_app: the installed leapcast does not use its installed synthesis results")
endif()

# The library exports the public API and nothing of SystemC, TBB, nlohmann or a backend's
# internals (cmake/package.cmake's version script).
file(GLOB libs ${prefix}/${LIBDIR}/libleapcast.so.*.*.*)
execute_process(COMMAND nm -D --defined-only -C ${libs} OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR symbols STREQUAL "")
  message(FATAL_ERROR "install_host_app: cannot list the symbols of '${libs}'")
endif()
string(REGEX REPLACE "\n$" "" symbols "${symbols}")
string(REPLACE "\n" ";" symbols "${symbols}")
list(LENGTH symbols count)
foreach(s IN LISTS symbols)
  if(NOT s MATCHES "^[0-9a-f]+ [A-Za-z] ((typeinfo |typeinfo name |vtable )?for )?leapcast::[A-Z]"
     AND NOT s MATCHES "^[0-9a-f]+ [A-Za-z] leapcast::[a-z_]+(\\[abi:cxx11\\])?\\("
     AND NOT s MATCHES "^[0-9a-f]+ [A-Za-z] sc_main$")
    message(FATAL_ERROR "install_host_app: libleapcast exports a non-API symbol: ${s}")
  endif()
endforeach()
message(STATUS "libleapcast exports ${count} symbols")
