robohop_module(NAME mapping
  SOURCES map_builder.cc
  DEPS robohop_core robohop_segmentation robohop_description robohop_graph nlohmann_json::nlohmann_json
  TESTS map_builder_test.cc
  TEST_DEPS robohop_simulation)
