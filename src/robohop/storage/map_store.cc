#include "robohop/storage/map_store.h"

#include <signal.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "robohop/core/error.h"
#include "robohop/core/fault_point.h"
#include "robohop/core/fnv.h"
#include "robohop/core/file_type.h"
#include "robohop/storage/map_store_internal.h"
#include "robohop/storage/sqlite_database.h"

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

// The pid in an AtomicFile partial name "<name>.partial-<pid>-<n>[-journal]"
// of `name`, or 0 when `file` is not one.
long PartialOwner(const std::string& file, const std::string& name) {
  const std::string prefix = name + ".partial-";
  if (file.compare(0, prefix.size(), prefix) != 0) return 0;
  std::string rest = file.substr(prefix.size());
  for (const char* suffix : {"-journal", "-wal", "-shm"}) {
    const std::string s(suffix);
    if (rest.size() > s.size() && rest.compare(rest.size() - s.size(), s.size(), s) == 0)
      rest.resize(rest.size() - s.size());
  }
  const std::size_t dash = rest.find('-');
  if (dash == 0 || dash == std::string::npos) return 0;
  if (rest.find_first_not_of("0123456789") != dash ||
      rest.find_first_not_of("0123456789", dash + 1) != std::string::npos || dash + 1 == rest.size())
    return 0;
  return std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
}

// Removes partial files of `path` whose writer is gone (killed: the caller
// holds the map's write lock, so no live robohop writes them).
void RemoveStalePartials(const std::string& path) {
  const fs::path p(path);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  const std::string name = p.filename().string();
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const long pid = PartialOwner(it->path().filename().string(), name);
    if (pid > 0 && kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove(it->path(), ignored);
    }
  }
}

// "day_left" for ".../day_left.db" and for its SaveNewMap partial file
// ".../day_left.db.partial-<pid>-<n>".
std::string MapStem(const std::string& map_path) {
  std::string name = fs::path(map_path).filename().string();
  const std::size_t partial = name.rfind(".partial-");
  if (partial != std::string::npos && partial > 0) {
    const std::string rest = name.substr(partial + 9);
    const std::size_t dash = rest.find('-');
    if (dash != std::string::npos && dash > 0 && dash + 1 < rest.size() &&
        rest.find_first_not_of("0123456789") == dash &&
        rest.find_first_not_of("0123456789", dash + 1) == std::string::npos)
      name.resize(partial);
  }
  return fs::path(name).stem().string();
}

}  // namespace

namespace storage_internal {
Session ImplicitSession(const std::vector<Frame>& frames, std::size_t nodes, const std::string& descriptor_name,
                        std::int64_t descriptor_dim, const std::string& build_options_json,
                        const std::string& map_path) {
  Fnv128 h;
  h.Text("robohop implicit session 1");
  h.Text(descriptor_name);
  h.Text(build_options_json);
  h.Int(frames.size());
  for (const Frame& f : frames) {
    h.Text(f.source_path);
    h.Int(static_cast<std::uint64_t>(f.width));
    h.Int(static_cast<std::uint64_t>(f.height));
  }
  h.Int(nodes);
  Session s;
  s.id = h.Hex();
  s.name = MapStem(map_path);
  s.build_options_json = build_options_json;
  s.descriptor_name = descriptor_name;
  s.descriptor_dim = descriptor_dim;
  return s;
}
}  // namespace storage_internal

Session ImplicitSession(const TopologicalMap& map, const std::string& map_path) {
  return storage_internal::ImplicitSession(map.frames, map.NumNodes(), map.descriptor_name, map.descriptors.cols(),
                                           map.build_options_json, map_path);
}

bool MapStoreOptions::IsValid(std::string* error) const {
  if (busy_timeout_ms <= 0) {
    if (error) *error = "busy_timeout_ms must be > 0, got " + std::to_string(busy_timeout_ms);
    return false;
  }
  return limits.IsValid(error);
}

std::unique_ptr<MapStore> OpenMapStore(const std::string& path, OpenMode mode) {
  return OpenMapStore(path, mode, MapStoreOptions{});
}

TopologicalMap LoadMap(const std::string& path, const MapParts& parts) {
  return OpenMapStore(path, OpenMode::kReadOnly)->Load(parts);
}

void CheckNewMapPath(const std::string& path, AtomicFile::Existing existing) {
  const std::string quoted = "'" + path + "'";
  std::error_code ec;
  const fs::file_type type = fs::symlink_status(path, ec).type();  // lstat
  if (ec) {
    if (ec.value() == ENOENT) return;  // nothing there: a new file
    throw Error("cannot write a map at " + quoted + ": " + std::strerror(ec.value()));
  }
  const char* rule = "; robohop replaces only a regular file that is a robohop map (remove it, "
                     "or choose another path)";
  if (type != fs::file_type::regular) {
    const char* name = FileTypeName(type);
    throw Error(quoted + " is " + (name != nullptr ? name : "not a regular file") + rule);
  }
  if (!storage_internal::HasMapHeader(path))
    throw Error(quoted + " is not a robohop map (no SQLite header with robohop's application_id)" + rule);
  Require(existing == AtomicFile::Existing::kReplace,
          quoted + " exists; pass --overwrite (Python: overwrite=True) to replace it");
}

void SaveNewMap(const TopologicalMap& map, const std::string& path, AtomicFile::Existing existing) {
  const MapWriteLock lock(path);
  SaveNewMap(map, lock, existing);
}

void SaveNewMap(const TopologicalMap& map, const MapWriteLock& lock, AtomicFile::Existing existing) {
  const std::string& path = lock.map_path();
  CheckNewMapPath(path, existing);
  RemoveStalePartials(path);
  AtomicFile file(path, existing);
  try {
    {
      const auto store = storage_internal::OpenPartialMapStore(file.partial_path());
      store->Save(map, FrameId(0));
    }  // closed: in rollback-journal mode the file is now self-contained
    RemoveSideFiles(file.partial_path());
    // A hot journal left beside `path` by a killed writer would be "rolled
    // back" into the new file on its next open: roll it back into the old
    // map (so a reader opening it meanwhile sees its last commit), or remove
    // it when there is no old map (no live writer owns it: we hold the map's
    // write lock). A map that is to be kept is left alone.
    std::error_code ec;
    const bool old_map = fs::exists(path, ec);
    if (existing == AtomicFile::Existing::kReplace || !old_map) {
      if (old_map) storage_internal::RollBackHotJournal(path, MapStoreOptions{}.busy_timeout_ms);
      RemoveSideFiles(path);
    }
    CheckNewMapPath(path, existing);  // again: something else may have been put there meanwhile
    file.Commit();
  } catch (...) {
    std::error_code ignored;
    for (const char* suffix : {"-journal", "-wal", "-shm"})
      fs::remove(file.partial_path() + suffix, ignored);
    throw;
  }
}

}  // namespace robohop
