robohop_module(NAME planning
  SOURCES planner.cc search_graph.cc
  DEPS robohop_core robohop_graph
  TESTS planner_test.cc planner_modes_test.cc distance_field_test.cc)
