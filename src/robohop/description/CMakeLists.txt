robohop_module(NAME description
  SOURCES describer.cc classical.cc npy.cc photometric.cc
  DEPS robohop_core opencv_imgproc
  TESTS describer_test.cc classical_test.cc npy_test.cc photometric_test.cc
  TEST_DEPS robohop_segmentation)

# Tuning/evaluation tool for the classical describer (segment-level
# Recall@1 on Gardens Point day_right vs day_left); not built by default.
option(ROBOHOP_BUILD_TOOLS "Build developer tools (tools/tune_classical)" OFF)
if(ROBOHOP_BUILD_TOOLS)
  add_executable(tune_classical ${PROJECT_SOURCE_DIR}/tools/tune_classical.cc)
  target_link_libraries(tune_classical PRIVATE robohop_description robohop_segmentation robohop_graph
                        opencv_imgcodecs Eigen3::Eigen CLI11::CLI11)
endif()
