robohop_module(NAME graph
  SOURCES graph_options.cc delaunay.cc edges.cc dot_kernel.cc aggregation.cc
  DEPS robohop_core robohop_keypoints Eigen3::Eigen
  TESTS graph_options_test.cc delaunay_test.cc edges_test.cc inter_edges_test.cc
        aggregation_test.cc dot_kernel_test.cc keypoint_edges_test.cc)
