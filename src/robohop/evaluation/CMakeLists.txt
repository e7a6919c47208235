robohop_module(NAME evaluation
  SOURCES localization_eval.cc association_eval.cc
  DEPS robohop_core robohop_mapping robohop_localization robohop_graph
       opencv_imgcodecs nlohmann_json::nlohmann_json
  TESTS localization_eval_test.cc association_eval_test.cc
  TEST_DEPS robohop_simulation)
