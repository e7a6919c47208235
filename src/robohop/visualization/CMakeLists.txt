robohop_module(NAME visualization
  SOURCES draw_style.cc draw_frame.cc draw_plan.cc plan_frames.cc image_out.cc heatmap.cc draw_pano.cc
          draw_navigation.cc
  DEPS robohop_core robohop_pano robohop_navigation opencv_imgproc fmt::fmt
  TESTS draw_frame_test.cc draw_plan_test.cc image_out_test.cc draw_demo_test.cc heatmap_test.cc draw_pano_test.cc
        draw_navigation_test.cc
  TEST_DEPS robohop_simulation)
