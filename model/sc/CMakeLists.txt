# model/sc: the cycle-level SystemC model of the accelerator (library leapcast_scmodel).

# Debian's libsystemc is built as C++17: every translation unit that includes SystemC must say
# so, or it references the C++20 API-version symbol the library does not export.
pkg_check_modules(SYSTEMC REQUIRED IMPORTED_TARGET systemc>=2.3.4)
if(NOT TARGET leapcast_systemc)
  add_library(leapcast_systemc INTERFACE)
  target_link_libraries(leapcast_systemc INTERFACE PkgConfig::SYSTEMC)
  target_compile_definitions(leapcast_systemc INTERFACE SC_CPLUSPLUS=201703L)
endif()

# The brick cache and the DRAM timing behind it, without SystemC: the RTL frame top's harness
# (model/rtl_bridge) times its DRAM with this same code.
add_library(leapcast_sc_dram STATIC src/voxel_cache.cpp)
target_include_directories(leapcast_sc_dram PUBLIC include)
target_link_libraries(leapcast_sc_dram PUBLIC leapcast_datapath PRIVATE leapcast_warnings)
set_target_properties(leapcast_sc_dram PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(leapcast_scmodel STATIC
  src/sim_config.cpp
  src/cpp_units.cpp
  src/counters.cpp
  src/bank_ports.cpp
  src/pipeline.cpp
  src/frame_engine.cpp
  src/accelerator.cpp
  src/sim_top.cpp)
target_include_directories(leapcast_scmodel PUBLIC include)
target_link_libraries(leapcast_scmodel PUBLIC leapcast_datapath leapcast_sc_dram leapcast_systemc
  PRIVATE leapcast_warnings)

# The Verilated units (model/rtl_bridge), when that library is part of the build. Generator
# expressions, so the order of add_subdirectory() calls does not matter.
target_sources(leapcast_scmodel PRIVATE src/rtl_units.cpp)
target_link_libraries(leapcast_scmodel PUBLIC $<TARGET_NAME_IF_EXISTS:leapcast_rtl_bridge>)
target_compile_definitions(leapcast_scmodel PUBLIC
  $<$<TARGET_EXISTS:leapcast_rtl_bridge>:LEAPCAST_HAVE_RTL_BRIDGE=1>)

leapcast_add_test(scmodel_test NO_MAIN
  SOURCES test/scmodel_test.cpp test/test_main.cpp test/synthetic_scene.cpp
  LIBS leapcast_scmodel leapcast_dp_test_fixture)
