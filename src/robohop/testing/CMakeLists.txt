# Test-only helpers: temporary directories, ../shared lookup, small synthetic
# images and maps (test_maps.h). Linked into every module's test executable.
add_library(robohop_testing STATIC testing.cc test_maps.cc)
target_include_directories(robohop_testing PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(robohop_testing PUBLIC robohop_core GTest::gtest PRIVATE SQLite::SQLite3)
target_compile_definitions(robohop_testing PRIVATE
  ROBOHOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
