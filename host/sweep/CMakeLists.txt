# host/sweep: the accelerator design-space sweep as independent jobs (plan, point CSV, merge).
add_library(leapcast_hwsweep STATIC src/hwsweep.cpp)
target_include_directories(leapcast_hwsweep PUBLIC include)
target_link_libraries(leapcast_hwsweep PUBLIC leapcast_driver leapcast_cost
  PRIVATE leapcast_hw_config leapcast_warnings)

leapcast_add_test(hwsweep_test SOURCES hwsweep_test.cpp LIBS leapcast_hwsweep leapcast_hw_config)

# The CLI end to end (label cli: it runs the leapcast binary; with the hardware backends it also
# renders one point on the systemc model).
if(LEAPCAST_WITH_HW)
  set(hwsweep_hw 1)
else()
  set(hwsweep_hw 0)
endif()
add_test(NAME hwsweep_cli_test
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:leapcast>
          ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_test ${hwsweep_hw})
set_tests_properties(hwsweep_cli_test PROPERTIES LABELS cli)

# The Slurm path against a real single-node Slurm (label slurm): the script starts munged,
# slurmctld and slurmd on loopback, runs a 4-point sweep as an array with run_slurm.sh and stops
# them; it skips (exit 77) where it cannot start them: not root, no slurm-wlm/munge, no HW build.
add_test(NAME hwsweep_slurm_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:leapcast>
          ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/slurm_test ${hwsweep_hw})
set_tests_properties(hwsweep_slurm_test PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 240)
