# Neural models through libtorch (SAM, FastSAM, DINOv2/DINO, CLIP). Torch
# headers stay in this module's *_torch.cc files, which are built into the
# plugin librobohop_torch.so (torch_plugin.h); the library itself forwards
# its public API to the plugin, loaded on first use (torch_loader.cc), so
# nothing that links robohop loads libtorch until a model runs. Without
# Torch there is no plugin and the same API says how to get it.

# --- folders, runtime, describers, CLIP text (block A) ---
set(models_sources_a model_folder.cc segment_inputs.cc factory.cc torch_loader.cc)
set(models_torch_sources_a torch_runtime_torch.cc describers_torch.cc)
set(models_tests_a model_folder_test.cc segment_inputs_test.cc describers_test.cc torch_plugin_test.cc)
# --- end block A ---

# --- SAM / FastSAM segmenters (block B) ---
set(models_sources_b sam_resize.cc sam_amg.cc sam_amg_pipeline.cc fastsam_decode.cc)
set(models_torch_sources_b sam_segmenter_torch.cc fastsam_segmenter_torch.cc)
set(models_tests_b sam_amg_test.cc fastsam_decode_test.cc sam_segmenter_test.cc fastsam_test.cc)
# The SAM/FastSAM tests write their stand-in models with
# tools/export/make_sam_test_models.py (sam_test_support.h).
set_source_files_properties(sam_segmenter_test.cc fastsam_test.cc PROPERTIES
  COMPILE_DEFINITIONS "ROBOHOP_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
if(ROBOHOP_BUILD_TESTS AND EXISTS /usr/bin/python3)
  # The script exits 77 exactly when python3 has no torch (a skip), 1 on a failure.
  add_test(NAME models_sam_export_python_test
           COMMAND /usr/bin/python3 test_sam_exporters.py
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tools/export)
  set_tests_properties(models_sam_export_python_test PROPERTIES SKIP_RETURN_CODE 77)
endif()
# --- end block B ---

set(models_sources ${models_sources_a} ${models_sources_b})
set(models_tests ${models_tests_a} ${models_tests_b})

robohop_module(NAME models
  SOURCES ${models_sources}
  DEPS robohop_core robohop_segmentation robohop_description robohop_text robohop_queries
       nlohmann_json::nlohmann_json
  TESTS ${models_tests})

if(ROBOHOP_TORCH_ENABLED)
  # The plugin: the torch sources, the static libraries they use (their
  # symbols kept local: only robohop_torch_plugin_api is exported), libtorch.
  add_library(robohop_torch MODULE ${models_torch_sources_a} ${models_torch_sources_b} torch_plugin_entry.cc)
  target_link_libraries(robohop_torch PRIVATE robohop_models ${TORCH_LIBRARIES})
  target_link_options(robohop_torch PRIVATE -Wl,--exclude-libs,ALL
                      -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/torch_plugin.map -Wl,--no-undefined)
  set_target_properties(robohop_torch PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ROBOHOP_PLUGIN_OUTPUT_DIR}
                        LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/torch_plugin.map)
  target_compile_definitions(robohop_models PRIVATE ROBOHOP_TORCH_PLUGIN_BUILT=1)
  install(TARGETS robohop_torch LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/robohop)
  if(TARGET robohop_models_test)
    add_dependencies(robohop_models_test robohop_torch)
    target_compile_definitions(robohop_models_test PRIVATE ROBOHOP_TORCH_PLUGIN_BUILT=1)
  endif()
endif()

# Tiny deterministic test models written by tools/export/make_test_models.py
# through the exporters' own logic (a SKIPPED file when python3 lacks torch).
set(ROBOHOP_TEST_MODELS_DIR ${PROJECT_BINARY_DIR}/test_models)
set(ROBOHOP_TEST_MODELS_DIR ${ROBOHOP_TEST_MODELS_DIR} PARENT_SCOPE)
set(models_export_dir ${PROJECT_SOURCE_DIR}/tools/export)
set(ROBOHOP_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with torch for test models and benchmarks")
if(EXISTS ${ROBOHOP_PYTHON})
  set(models_make_test_models ${ROBOHOP_PYTHON} ${models_export_dir}/make_test_models.py
      ${ROBOHOP_TEST_MODELS_DIR})
else()
  set(models_make_test_models ${CMAKE_COMMAND} -E echo "${ROBOHOP_PYTHON} not found"
      > ${ROBOHOP_TEST_MODELS_DIR}/SKIPPED)
endif()
file(MAKE_DIRECTORY ${ROBOHOP_TEST_MODELS_DIR})
add_custom_command(
  OUTPUT ${ROBOHOP_TEST_MODELS_DIR}/stamp
  COMMAND ${models_make_test_models}
  COMMAND ${CMAKE_COMMAND} -E touch ${ROBOHOP_TEST_MODELS_DIR}/stamp
  DEPENDS ${models_export_dir}/make_test_models.py ${models_export_dir}/robohop_export.py
          ${models_export_dir}/stand_ins.py
  COMMENT "Writing tiny test models")
add_custom_target(robohop_test_models DEPENDS ${ROBOHOP_TEST_MODELS_DIR}/stamp)
if(TARGET robohop_models_test)
  add_dependencies(robohop_models_test robohop_test_models)
  target_compile_definitions(robohop_models_test PRIVATE
    ROBOHOP_TEST_MODELS_DIR="${ROBOHOP_TEST_MODELS_DIR}")
endif()
if(ROBOHOP_BUILD_TESTS AND EXISTS ${ROBOHOP_PYTHON})
  # The script exits 77 exactly when python3 has no torch (a skip), 1 on a failure.
  add_test(NAME models_export_python_test
           COMMAND ${ROBOHOP_PYTHON} test_exporters.py
           WORKING_DIRECTORY ${models_export_dir})
  set_tests_properties(models_export_python_test PROPERTIES SKIP_RETURN_CODE 77)
endif()
