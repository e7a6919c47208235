robohop_module(NAME storage
  SOURCES map_store.cc sqlite_map_store.cc map_tables.cc sqlite_database.cc map_lock.cc fault_vfs.cc index_table.cc
  DEPS robohop_core SQLite::SQLite3 nlohmann_json::nlohmann_json
  TESTS map_store_test.cc map_store_errors_test.cc)
target_compile_definitions(robohop_storage PRIVATE ROBOHOP_VERSION="${PROJECT_VERSION}")
