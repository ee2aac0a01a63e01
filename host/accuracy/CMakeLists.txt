# host/accuracy: the accuracy-versus-time study (metrics, sweep, Pareto plots).
add_library(leapcast_accuracy STATIC src/continuous.cpp src/fields.cpp src/metrics.cpp src/plot.cpp src/sweep.cpp)
target_include_directories(leapcast_accuracy PUBLIC include)
target_link_libraries(leapcast_accuracy PUBLIC leapcast_driver PkgConfig::PLPLOT
                      PRIVATE leapcast_hw_config leapcast_warnings)

leapcast_add_test(accuracy_test SOURCES accuracy_test.cpp LIBS leapcast_accuracy)
