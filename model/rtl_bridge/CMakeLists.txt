# model/rtl_bridge: the Verilated RTL units (rtl/) behind the model/datapath unit signatures.
add_library(leapcast_rtl_bridge STATIC src/units.cpp src/frame_top.cpp)
target_include_directories(leapcast_rtl_bridge PUBLIC include PRIVATE src)
target_link_libraries(leapcast_rtl_bridge PUBLIC leapcast_datapath leapcast_sc_dram
                      PRIVATE leapcast_rtl_vl leapcast_warnings)
set_target_properties(leapcast_rtl_bridge PROPERTIES POSITION_INDEPENDENT_CODE ON)

leapcast_add_test(rtl_bridge_test SOURCES test/units_test.cpp LIBS leapcast_rtl_bridge)

# Measures transactions per second of every wrapped unit; not a test (it asserts nothing).
add_executable(rtl_bridge_throughput test/throughput.cpp)
target_link_libraries(rtl_bridge_throughput PRIVATE leapcast_rtl_bridge leapcast_warnings)
