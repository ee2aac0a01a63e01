# tests/rtlframe: the RTL frame top against the SystemC cycle model (frame cycles, counters) and
# exact (image bytes) on whole frames. The small scenes are in the fast bitexact subset, the
# 128 x 128 frames (the simulation-speed measurement) under rtlframe. (One label each:
# gtest_discover_tests does not pass a list of labels through.)
if(LEAPCAST_WITH_HW)
  foreach(variant IN ITEMS small full)
    set(name rtlframe_test)
    set(labels bitexact)
    if(variant STREQUAL "full")
      set(name rtlframe_full_test)
      set(labels rtlframe)
    endif()
    leapcast_add_test(${name} NO_MAIN
      SOURCES rtlframe_test.cpp ${PROJECT_SOURCE_DIR}/model/sc/test/test_main.cpp
      LIBS leapcast_driver leapcast_program leapcast_prep leapcast_scmodel leapcast_rtl_bridge
           leapcast_cost
           leapcast_test_phantoms
      LABELS ${labels})
    if(variant STREQUAL "full")
      target_compile_definitions(${name} PRIVATE LEAPCAST_RTLFRAME_FULL)
    endif()
  endforeach()
endif()
