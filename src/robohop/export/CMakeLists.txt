# libzip (Debian's libzip-dev) writes the npz archives and zlib gives CRC-32:
# both private to the module (zip_writer.cc).
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET GLOBAL libzip>=1.6)
robohop_module(NAME export
  SOURCES export.cc npz.cc zip_writer.cc
  DEPS robohop_core fmt::fmt
  TESTS export_test.cc npz_test.cc
  TEST_DEPS nlohmann_json::nlohmann_json)
target_link_libraries(robohop_export PRIVATE PkgConfig::LIBZIP ZLIB::ZLIB)
