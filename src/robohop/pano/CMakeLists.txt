robohop_module(NAME pano
  SOURCES pano.cc pano_split.cc
  DEPS robohop_core opencv_imgproc nlohmann_json::nlohmann_json
  TESTS pano_test.cc)
