robohop_module(NAME simulation
  SOURCES demo_sequence.cc demo_scene.cc demo_render.cc synthetic_map.cc
          world.cc world_generate.cc looks.cc render.cc motion.cc teach_run.cc teach_write.cc topdown.cc
          bumper_reflex.cc robot.cc illumination.cc
  DEPS robohop_core robohop_graph opencv_imgproc nlohmann_json::nlohmann_json fmt::fmt
  TESTS demo_sequence_test.cc synthetic_map_test.cc world_test.cc world_change_test.cc render_test.cc motion_test.cc teach_test.cc
        bumper_reflex_test.cc robot_test.cc illumination_test.cc)
