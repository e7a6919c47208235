find_package(ZLIB REQUIRED)

robohop_module(NAME text
  SOURCES clip_tokenizer.cc
  DEPS robohop_core ZLIB::ZLIB
  TESTS clip_tokenizer_test.cc)
