# tests/common: helpers shared by the whole-frame tests.
add_library(leapcast_test_phantoms STATIC test_phantoms.cpp)
target_include_directories(leapcast_test_phantoms PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(leapcast_test_phantoms PUBLIC leapcast_types PRIVATE leapcast_prep leapcast_driver
                      leapcast_warnings)
