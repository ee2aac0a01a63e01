# host/sweep: the accelerator design-space sweep as independent jobs (plan, point CSV, merge).
add_library(leapcast_hwsweep STATIC src/hwsweep.cpp)
target_include_directories(leapcast_hwsweep PUBLIC include)
target_link_libraries(leapcast_hwsweep PUBLIC leapcast_driver PRIVATE leapcast_warnings)

leapcast_add_test(hwsweep_test SOURCES hwsweep_test.cpp LIBS leapcast_hwsweep)
