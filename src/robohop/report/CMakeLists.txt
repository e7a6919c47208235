# The JSON of the shared typed results (plan, localization, navigation
# step, query answer), written in one place for the CLI, Python, ROS and the viewer.
robohop_module(NAME report
  SOURCES report.cc query.cc
  DEPS robohop_core robohop_planning robohop_localization robohop_navigation robohop_queries nlohmann_json::nlohmann_json
  TESTS report_test.cc query_test.cc)
