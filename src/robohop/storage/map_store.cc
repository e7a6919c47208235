#include "robohop/storage/map_store.h"

#include <filesystem>
#include <system_error>

#include "robohop/core/error.h"

namespace robohop {
namespace fs = std::filesystem;
namespace {

// Removes `path` if present; throws Error naming it when that fails.
void RemoveIfPresent(const fs::path& path) {
  std::error_code ec;
  fs::remove(path, ec);
  Require(!ec, "cannot remove '" + path.string() + "': " + ec.message());
}

// SQLite's side files of a database (rollback journal, WAL, shared memory).
void RemoveSideFiles(const std::string& db_path) {
  for (const char* suffix : {"-journal", "-wal", "-shm"}) RemoveIfPresent(db_path + suffix);
}

}  // namespace

bool MapStoreOptions::IsValid(std::string* error) const {
  if (busy_timeout_ms <= 0) {
    if (error) *error = "busy_timeout_ms must be > 0, got " + std::to_string(busy_timeout_ms);
    return false;
  }
  return true;
}

std::unique_ptr<MapStore> OpenMapStore(const std::string& path, OpenMode mode) {
  return OpenMapStore(path, mode, MapStoreOptions{});
}

TopologicalMap LoadMap(const std::string& path) {
  return OpenMapStore(path, OpenMode::kReadOnly)->Load();
}

void SaveNewMap(const TopologicalMap& map, const std::string& path) {
  const std::string partial = path + ".partial";
  RemoveIfPresent(partial);  // a stale one from an interrupted run
  RemoveSideFiles(partial);
  try {
    {
      const auto store = OpenMapStore(partial, OpenMode::kReadWrite);
      store->Save(map, FrameId(0));
    }  // closed: in rollback-journal mode the file is now self-contained
    // A hot journal left beside `path` by a crashed writer would be "rolled
    // back" into the new file on its next open: remove it before the rename.
    RemoveSideFiles(path);
    std::error_code ec;
    fs::rename(partial, path, ec);
    Require(!ec, "cannot rename '" + partial + "' to '" + path + "': " + ec.message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(partial, ignored);
    fs::remove(partial + "-journal", ignored);
    throw;
  }
}

}  // namespace robohop
