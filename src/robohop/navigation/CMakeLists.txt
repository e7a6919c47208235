# Controllers that turn observations into (v, omega) (issue 5): discrete
# plan-node hopping and continuous path-length weighted servoing.
robohop_module(NAME navigation
  SOURCES observation.cc command.cc goal_distances.cc discrete_controller.cc continuous_controller.cc
          localize_frame.cc navigator.cc
  DEPS robohop_core robohop_planning robohop_localization robohop_mapping robohop_queries
  TESTS controllers_test.cc navigator_test.cc
  TEST_DEPS robohop_simulation robohop_sessions robohop_sessions_testing)
