# robohop_module(NAME name SOURCES ... DEPS ... [TESTS ...] [TEST_DEPS ...])
# One folder = one module = one static library `robohop_<name>` and, when
# tests are enabled, one GoogleTest executable `robohop_<name>_test` whose
# cases are registered with CTest one by one.
function(robohop_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;DEPS;TESTS;TEST_DEPS" ${ARGN})
  set(target robohop_${M_NAME})
  add_library(${target} STATIC ${M_SOURCES})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${target} PUBLIC ${M_DEPS})
  if(ROBOHOP_BUILD_TESTS AND M_TESTS)
    add_executable(${target}_test ${M_TESTS})
    # Tests may write fixtures and compare decoders with OpenCV's imgcodecs;
    # the libraries themselves never link it (core/image_io.h).
    target_link_libraries(${target}_test PRIVATE ${target} ${M_TEST_DEPS}
                          robohop_testing GTest::gtest GTest::gtest_main opencv_imgcodecs)
    gtest_discover_tests(${target}_test
      WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
      # Listing the tests of a libtorch-linked executable on a loaded
      # 2-core machine took over 60 s once; a slow start is not a failure.
      DISCOVERY_TIMEOUT 300)
  endif()
endfunction()
