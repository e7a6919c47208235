robohop_module(NAME localization
  SOURCES retrieval.cc localizer.cc verification.cc alignment.cc
  DEPS robohop_core robohop_keypoints robohop_graph robohop_mapping
  TESTS retrieval_test.cc localizer_test.cc verification_test.cc alignment_test.cc
  TEST_DEPS robohop_simulation)
