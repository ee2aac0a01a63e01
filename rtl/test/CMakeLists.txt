# Randomised equivalence tests: every RTL unit channel against its model/datapath function, and
# the whole pipe_top against a chain of them. The datapath is the golden reference, which is why
# these tests (and only they) reach above rtl/.
leapcast_add_test(rtl_units_test
  SOURCES skip_unit_test.cpp sample_addr_test.cpp trilinear_test.cpp gradient_test.cpp
          classifier_test.cpp shader_test.cpp compositor_test.cpp pipe_top_test.cpp
          ray_setup_test.cpp
  LIBS leapcast_rtl_vl leapcast_datapath)
target_include_directories(rtl_units_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
