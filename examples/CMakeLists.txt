# examples/: programs that use leapcast the way an outside project does, through the installed
# package. They are not part of this build; the test below builds them against an install.

# Installs this build into a fresh prefix, configures and builds host_app/ against that prefix
# (never this build tree), and runs it. Under the sanitizers the installed library needs the
# sanitizer runtime first in the process, so the outside build gets the same flags.
set(LEAPCAST_EXAMPLE_FLAGS "")
if(LEAPCAST_SANITIZE)
  set(LEAPCAST_EXAMPLE_FLAGS "-fsanitize=address,undefined -fno-omit-frame-pointer")
endif()
add_test(NAME install_host_app
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_host_app
          -DEXAMPLE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/host_app
          -DCXX=${CMAKE_CXX_COMPILER} "-DCXX_FLAGS=${LEAPCAST_EXAMPLE_FLAGS}"
          -DEXPECT_HW=${LEAPCAST_WITH_HW} -DPYTHON=${LEAPCAST_PYTHON_EXECUTABLE}
          -DPYTHON_DIR=${LEAPCAST_PYTHON_DIR} -DREADME=${PROJECT_SOURCE_DIR}/README.md
          -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install_host_app PROPERTIES LABELS "install" TIMEOUT 300
  ENVIRONMENT SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1)
