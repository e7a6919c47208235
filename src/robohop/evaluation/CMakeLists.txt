robohop_module(NAME evaluation
  SOURCES localization_eval.cc
  DEPS robohop_core robohop_mapping robohop_localization robohop_graph
  TESTS localization_eval_test.cc
  TEST_DEPS robohop_simulation)
