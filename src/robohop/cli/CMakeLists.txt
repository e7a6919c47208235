robohop_module(NAME cli
  SOURCES core_table.cc navigation_table.cc model_table.cc run_map.cc run_plan.cc run_localize.cc run_demo.cc flags.cc declared_flags.cc
          run_bench.cc run_export.cc bench_measure.cc run_pano.cc run_association.cc
          run_query.cc run_tokenize.cc run_sim.cc run_navigate.cc run_eval_navigation.cc run_serve.cc run_merge.cc
  DEPS robohop_core robohop_mapping robohop_storage robohop_planning robohop_localization
       robohop_evaluation robohop_visualization robohop_simulation robohop_pano robohop_export robohop_models robohop_queries robohop_llm robohop_navigation robohop_report robohop_server robohop_sessions CLI11::CLI11 fmt::fmt
       nlohmann_json::nlohmann_json
  TESTS cli_test.cc flags_test.cc fault_injection_test.cc full_disk_test.cc commands_test.cc bench_export_test.cc pano_eval_cli_test.cc model_cli_test.cc sim_cli_test.cc navigation_cli_test.cc
        navigate_eval_parity_test.cc typed_results_test.cc merge_cli_test.cc shard_cli_test.cc index_cli_test.cc
  TEST_DEPS SQLite::SQLite3)

add_executable(robohop main.cc)
target_link_libraries(robohop PRIVATE robohop_cli)
set_target_properties(robohop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# The plugins it loads on demand are built with it (core/plugin.h).
add_dependencies(robohop robohop_opencv_io)
if(TARGET robohop_torch)
  add_dependencies(robohop robohop_torch)
endif()
if(TARGET robohop_cli_test)
  target_compile_definitions(robohop_cli_test PRIVATE ROBOHOP_BIN="$<TARGET_FILE:robohop>"
                             ROBOHOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(robohop_cli_test robohop)
endif()
install(TARGETS robohop RUNTIME DESTINATION bin)
if(TARGET robohop_cli_test)
  add_dependencies(robohop_cli_test robohop_test_models)
  target_compile_definitions(robohop_cli_test PRIVATE ROBOHOP_TEST_MODELS_DIR="${ROBOHOP_TEST_MODELS_DIR}")
endif()

# The binary starts lean: no libtorch, Qt, GDAL, HDF5, FFmpeg or ROS library is
# linked (they come with the plugins, on demand). Start-up time and memory:
# bench/startup.py; the library count: bench/readme_claims.py.
if(ROBOHOP_BUILD_TESTS)
  add_test(NAME cli_binary_links_no_heavy_library
           COMMAND sh -c "out=$(ldd \"$1\") || exit 1; echo \"$out\" | grep -q libopencv_core || exit 1; echo \"$out\" | grep -E 'libtorch|libc10|Qt5|libgdal|libhdf5|libavcodec|opencv_imgcodecs|opencv_videoio|opencv_highgui|libroscpp|librosbag|librostime' && exit 1; exit 0"
                   sh $<TARGET_FILE:robohop>)
endif()
