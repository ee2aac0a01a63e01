# tests/hardcases: brief section 4's hard cases and random-scene properties on every backend in
# the build (labels hardcases and property).
set(_hard_libs leapcast_driver leapcast_software_internals leapcast_exact_internals leapcast_reference)
set(_hard_main "")
set(_hard_no_main "")
if(LEAPCAST_WITH_HW)
  list(APPEND _hard_libs leapcast_scmodel)
  set(_hard_main ${PROJECT_SOURCE_DIR}/model/sc/test/test_main.cpp)
  set(_hard_no_main NO_MAIN)
endif()

add_library(leapcast_hard_scenes STATIC hard_scenes.cpp)
target_link_libraries(leapcast_hard_scenes PUBLIC ${_hard_libs} GTest::gtest PRIVATE leapcast_warnings)
if(LEAPCAST_WITH_HW)
  target_compile_definitions(leapcast_hard_scenes PRIVATE LEAPCAST_WITH_HW=1)
endif()

leapcast_add_test(hardcases_test ${_hard_no_main} SOURCES hardcases_test.cpp ${_hard_main}
  LIBS leapcast_hard_scenes LABELS hardcases)
leapcast_add_test(property_test ${_hard_no_main} SOURCES property_test.cpp ${_hard_main}
  LIBS leapcast_hard_scenes LABELS property)
leapcast_add_test(bad_field_test ${_hard_no_main} SOURCES bad_field_test.cpp ${_hard_main}
  LIBS leapcast_hard_scenes LABELS hardcases)
leapcast_add_test(leap_margin_test ${_hard_no_main} SOURCES leap_margin_test.cpp ${_hard_main}
  LIBS leapcast_hard_scenes LABELS hardcases)
