# host/prep/: phantoms, lumen segmentation and the preprocessing pipeline (Ds, camera, cache).

# The cache's content checksums (XXH3-64).
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)

add_library(leapcast_prep STATIC
  phantom.cpp
  pipe_phantom.cpp
  colon_phantom.cpp
  segment.cpp
  suggest_camera.cpp
  prep.cpp
  prefilter.cpp
  resample.cpp
  cleanse.cpp
  cache.cpp)
target_include_directories(leapcast_prep PUBLIC include PRIVATE .)
target_link_libraries(leapcast_prep
  PUBLIC leapcast_types nlohmann_json::nlohmann_json
  PRIVATE leapcast_io TBB::tbb PkgConfig::XXHASH leapcast_warnings)

leapcast_add_test(prep_phantom_test SOURCES phantom_test.cpp LIBS leapcast_prep)
leapcast_add_test(prep_segment_test SOURCES segment_test.cpp LIBS leapcast_prep leapcast_io)
leapcast_add_test(prep_test SOURCES prep_test.cpp LIBS leapcast_prep leapcast_io TBB::tbb)

add_executable(leapcast_prep_bench prep_bench.cpp)
target_link_libraries(leapcast_prep_bench PRIVATE leapcast_prep leapcast_io TBB::tbb leapcast_warnings)
target_compile_definitions(leapcast_prep_bench PRIVATE LEAPCAST_DATA_DIR="${LEAPCAST_DATA_DIR}")
leapcast_add_test(prep_cleanse_test SOURCES cleanse_test.cpp LIBS leapcast_prep leapcast_driver)
leapcast_add_test(prep_prefilter_test SOURCES prefilter_test.cpp LIBS leapcast_prep leapcast_driver
                  leapcast_test_phantoms)
leapcast_add_test(prep_resample_test SOURCES resample_test.cpp LIBS leapcast_prep leapcast_driver
                  leapcast_test_phantoms)
