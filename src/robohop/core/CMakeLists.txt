robohop_module(NAME core
  SOURCES rle.cc types.cc map.cc matrix.cc image_io.cc progress.cc atomic_file.cc fault_point.cc limits.cc
  DEPS opencv_core opencv_imgproc opencv_imgcodecs Eigen3::Eigen
  TESTS error_test.cc rle_test.cc types_test.cc map_test.cc image_io_test.cc)
