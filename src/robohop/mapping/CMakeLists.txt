robohop_module(NAME mapping
  SOURCES map_builder.cc map_options.cc map_clip.cc shards.cc
  DEPS robohop_core robohop_segmentation robohop_description robohop_graph robohop_keypoints robohop_queries robohop_models robohop_storage nlohmann_json::nlohmann_json fmt::fmt
  TESTS map_builder_test.cc clip_mapping_test.cc map_options_test.cc shards_test.cc
  TEST_DEPS robohop_simulation)
if(TARGET robohop_mapping_test)
  add_dependencies(robohop_mapping_test robohop_test_models)
  target_compile_definitions(robohop_mapping_test PRIVATE ROBOHOP_TEST_MODELS_DIR="${ROBOHOP_TEST_MODELS_DIR}")
endif()
