find_package(ZLIB REQUIRED)
# Unicode case mapping and character classes (libicu-dev).
find_package(ICU REQUIRED COMPONENTS uc)

robohop_module(NAME text
  SOURCES clip_tokenizer.cc unicode.cc
  DEPS robohop_core ZLIB::ZLIB
  TESTS clip_tokenizer_test.cc unicode_test.cc)
target_link_libraries(robohop_text PRIVATE ICU::uc)
if(TARGET robohop_text_test)
  # clip_reference.py, run by the tests with /usr/bin/python3.
  target_compile_definitions(robohop_text_test PRIVATE
    ROBOHOP_TEXT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()
