robohop_module(NAME evaluation
  SOURCES localization_eval.cc association_eval.cc yaw_eval.cc navigation_eval.cc navigation_eval_world.cc
          navigation_eval_episode.cc navigation_eval_shard.cc
  DEPS robohop_core robohop_mapping robohop_localization robohop_graph robohop_navigation robohop_sessions robohop_pano
       robohop_simulation fmt::fmt
       nlohmann_json::nlohmann_json
  TESTS localization_eval_test.cc association_eval_test.cc yaw_eval_test.cc navigation_eval_test.cc
        navigation_eval_shard_test.cc
  TEST_DEPS robohop_simulation)
