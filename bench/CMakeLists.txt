# Google Benchmark suites (speed and memory targets live here, never in
# tests). Run: build/bench/robohop_bench [--benchmark_filter=...]
add_executable(robohop_bench
  bench_main.cc bench_pipeline.cc bench_graph.cc bench_planning.cc bench_retrieval.cc bench_storage.cc
  bench_render.cc bench_navigation.cc bench_keypoints.cc bench_sessions.cc bench_shards.cc)
target_link_libraries(robohop_bench PRIVATE
  robohop_mapping robohop_graph robohop_planning robohop_localization robohop_localization_index robohop_storage
  robohop_simulation robohop_navigation robohop_keypoints
  robohop_cli  # cli/bench_measure.h: peak memory per fixture, as `robohop bench` measures it; cli::RunMerge
  benchmark::benchmark)
target_compile_definitions(robohop_bench PRIVATE
  ROBOHOP_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
# Links across sessions on two frame-aligned traversals (issue 26's
# acceptance: precision and the frames linked), not timed:
# build/bench/robohop_link_sessions day_left.db day_right.db
# (bench/gardens_point_links.sh maps Gardens Point and runs it).
add_executable(robohop_link_sessions link_sessions.cc)
target_link_libraries(robohop_link_sessions PRIVATE robohop_sessions robohop_storage)
if(ROBOHOP_TORCH_ENABLED)  # SAM AMG: model vs our pre/post-processing time
  # + DINOv2/CLIP describers; the public model API runs through the plugin,
  # the forward-pass timings call the torch runtime helpers directly.
  target_sources(robohop_bench PRIVATE bench_sam.cc bench_models.cc
                 ${PROJECT_SOURCE_DIR}/src/robohop/models/torch_runtime_torch.cc)
  target_link_libraries(robohop_bench PRIVATE robohop_models ${TORCH_LIBRARIES})
  add_dependencies(robohop_bench robohop_torch)
  target_compile_definitions(robohop_bench PRIVATE ROBOHOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# bench/startup.py stops on a command that exits non-zero (a failing
# command's time measures nothing): exit 1, naming the command.
if(ROBOHOP_BUILD_TESTS AND EXISTS /usr/bin/python3)
  add_test(NAME bench_startup_fails_on_nonzero_exit
           COMMAND sh -c "out=$(/usr/bin/python3 \"$1\" /bin/false --runs 1 2>&1); rc=$?; echo \"$out\"; test $rc -eq 1 && echo \"$out\" | grep -q '/bin/false --help. failed (exit status 1)'"
                   sh ${CMAKE_CURRENT_SOURCE_DIR}/startup.py)
endif()

# The retrieval index at scale (issue 28; docs/SCALE.md 'Retrieval index'):
# build time, memory, one frame's search time and recall@1 against exact
# on a synthetic map's own query segments, one index built per method:
# OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 build/bench/robohop_index_scale --nodes 1000000 exact auto
add_executable(robohop_index_scale index_scale.cc)
target_link_libraries(robohop_index_scale PRIVATE robohop_localization robohop_simulation nlohmann_json::nlohmann_json)
