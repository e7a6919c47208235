robohop_module(NAME keypoints
  SOURCES keypoints.cc
  DEPS robohop_core opencv_core opencv_imgproc opencv_features2d opencv_calib3d
  TESTS keypoints_test.cc)
