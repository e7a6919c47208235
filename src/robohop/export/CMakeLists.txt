robohop_module(NAME export
  SOURCES export.cc npz.cc zip_writer.cc
  DEPS robohop_core fmt::fmt
  TESTS export_test.cc npz_test.cc
  TEST_DEPS nlohmann_json::nlohmann_json)
