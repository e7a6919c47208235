robohop_module(NAME segmentation
  SOURCES segmenter.cc label_segments.cc felzenszwalb.cc coco_rle.cc
  DEPS robohop_core opencv_imgproc nlohmann_json::nlohmann_json
  TESTS segmenter_test.cc felzenszwalb_test.cc coco_rle_test.cc
  TEST_DEPS opencv_ximgproc)  # the reference the Felzenszwalb test compares with
