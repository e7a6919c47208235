# Test-only helpers: temporary directories, ../shared lookup, small synthetic
# images. Linked into every module's test executable.
add_library(robohop_testing STATIC testing.cc)
target_include_directories(robohop_testing PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(robohop_testing PUBLIC robohop_core GTest::gtest)
target_compile_definitions(robohop_testing PRIVATE
  ROBOHOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
