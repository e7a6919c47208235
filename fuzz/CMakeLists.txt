# libFuzzer targets (clang; ROBOHOP_BUILD_FUZZERS=ON, built and run by
# scripts/sanitize.sh). One target per importer or parser that reads bytes a
# user or another program gave us; seeds in corpus/<target>/.
function(robohop_fuzzer name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endfunction()

robohop_fuzzer(rle_fuzz robohop_core)
robohop_fuzzer(npy_fuzz robohop_description)
robohop_fuzzer(coco_rle_fuzz robohop_segmentation)
robohop_fuzzer(pano_json_fuzz robohop_pano)
robohop_fuzzer(clip_tokenizer_fuzz robohop_text)
target_compile_definitions(clip_tokenizer_fuzz PRIVATE ROBOHOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
robohop_fuzzer(llm_reply_fuzz robohop_llm)
robohop_fuzzer(map_file_fuzz robohop_storage)

add_custom_target(fuzzers DEPENDS rle_fuzz npy_fuzz coco_rle_fuzz pano_json_fuzz
                                  clip_tokenizer_fuzz llm_reply_fuzz map_file_fuzz)
