# host/python: the Python module `leapcast` (pybind11), built when pybind11 is found.
#
# Not under the sanitizers: the module would need the ASan runtime preloaded into an
# uninstrumented Python, which proves nothing about our code that the C++ tests do not.
set(LEAPCAST_PYTHON_EXECUTABLE "" CACHE INTERNAL "Python the module is built for")
set(LEAPCAST_PYTHON_VERSION "" CACHE INTERNAL "Python version the module is built for")
if(LEAPCAST_SANITIZE)
  message(STATUS "leapcast: Python module skipped under LEAPCAST_SANITIZE")
  return()
endif()
# numpy and pytest come from Debian (python3-numpy, python3-pytest), so the module is built for
# Debian's interpreter unless -DPython3_EXECUTABLE names another (a pyenv shim may come first in
# PATH and lack both).
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND OR NOT Python3_FOUND)
  message(STATUS "leapcast: pybind11 or Python 3 not found, the Python module is not built")
  return()
endif()

pybind11_add_module(leapcast_python module.cpp)
set_target_properties(leapcast_python PROPERTIES OUTPUT_NAME leapcast)
target_link_libraries(leapcast_python PRIVATE leapcast_driver leapcast_io leapcast_warnings)

# Debian's python3 searches lib/python3/dist-packages under /usr; elsewhere set PYTHONPATH.
set(LEAPCAST_PYTHON_DIR lib/python3/dist-packages CACHE STRING
    "Where the Python module is installed, relative to the prefix")
install(TARGETS leapcast_python LIBRARY DESTINATION ${LEAPCAST_PYTHON_DIR} COMPONENT python)
# For the install test (examples/), which imports the installed module.
set(LEAPCAST_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "Python the module is built for")
# For the .deb: the module is built for this one minor version (its file name says cpython-3XY).
set(LEAPCAST_PYTHON_VERSION "${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}" CACHE INTERNAL
    "Python version the module is built for")

# pytest on the module as built (PYTHONPATH is this folder), with the interpreter it is built for;
# LEAPCAST_CLI names the program, whose renders of the same scene the module must match byte for byte.
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pytest"
  RESULT_VARIABLE LEAPCAST_PYTEST_MISSING OUTPUT_QUIET ERROR_QUIET)
if(NOT LEAPCAST_PYTEST_MISSING)
  add_test(NAME python_test
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/test_leapcast.py)
  set_tests_properties(python_test PROPERTIES LABELS unit TIMEOUT 300 ENVIRONMENT
    "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1;LEAPCAST_HAS_HW=${LEAPCAST_WITH_HW};LEAPCAST_CLI=$<TARGET_FILE:leapcast>")
else()
  message(WARNING "leapcast: ${Python3_EXECUTABLE} lacks numpy or pytest, python_test not "
                  "registered (apt-get install python3-numpy python3-pytest)")
endif()
