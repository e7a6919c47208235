robohop_module(NAME planning
  SOURCES planner.cc search_graph.cc
  DEPS robohop_core robohop_graph
  TESTS planner_test.cc planner_modes_test.cc distance_field_test.cc planner_sessions_test.cc
        contracted_graph_test.cc
  TEST_DEPS robohop_mapping robohop_sessions robohop_sessions_testing robohop_simulation)
