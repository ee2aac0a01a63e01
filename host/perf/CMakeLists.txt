# host/perf: this machine's limits (memory bandwidth, gather rate, peak SIMD), for the roofline.
add_library(leapcast_perf STATIC src/roofline_kernels.cpp src/roofline_probe.cpp)
target_include_directories(leapcast_perf PUBLIC include)
# foreach_target re-includes the kernel file by name from its own folder.
target_include_directories(leapcast_perf PRIVATE src)
target_link_libraries(leapcast_perf PRIVATE hwy::hwy leapcast_warnings Threads::Threads)

leapcast_add_test(roofline_probe_test SOURCES roofline_probe_test.cpp LIBS leapcast_perf)
