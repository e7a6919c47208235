# Google Benchmark suites (speed and memory targets live here, never in
# tests). Run: build/bench/robohop_bench [--benchmark_filter=...]
add_executable(robohop_bench
  bench_main.cc bench_pipeline.cc bench_graph.cc bench_planning.cc bench_retrieval.cc bench_storage.cc
  bench_render.cc bench_navigation.cc bench_keypoints.cc)
target_link_libraries(robohop_bench PRIVATE
  robohop_mapping robohop_graph robohop_planning robohop_localization robohop_storage
  robohop_simulation robohop_navigation robohop_keypoints benchmark::benchmark)
target_compile_definitions(robohop_bench PRIVATE
  ROBOHOP_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
if(ROBOHOP_TORCH_ENABLED)  # SAM AMG: model vs our pre/post-processing time
  # + DINOv2/CLIP describers; the public model API runs through the plugin,
  # the forward-pass timings call the torch runtime helpers directly.
  target_sources(robohop_bench PRIVATE bench_sam.cc bench_models.cc
                 ${PROJECT_SOURCE_DIR}/src/robohop/models/torch_runtime_torch.cc)
  target_link_libraries(robohop_bench PRIVATE robohop_models ${TORCH_LIBRARIES})
  add_dependencies(robohop_bench robohop_torch)
  target_compile_definitions(robohop_bench PRIVATE ROBOHOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
