robohop_module(NAME simulation
  SOURCES demo_sequence.cc demo_scene.cc demo_render.cc synthetic_map.cc
  DEPS robohop_core robohop_graph opencv_imgproc
  TESTS demo_sequence_test.cc synthetic_map_test.cc)
