// Private to the storage module.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "robohop/storage/map_store.h"

namespace robohop::storage_internal {

// OpenMapStore without taking the MapWriteLock: for files private to their
// writer (SaveNewMap's partial file).
std::unique_ptr<MapStore> OpenUnlockedMapStore(const std::string& path, OpenMode mode,
                                               const MapStoreOptions& options);

// True when `path` starts with an SQLite header whose application_id is a
// robohop map's (reads its first 100 bytes; false when it cannot be read).
bool HasMapHeader(const std::string& path);

// ImplicitSession from its parts (what a file without session records holds:
// frames, node count, metadata), for the loader and the schema-3 migration.
Session ImplicitSession(const std::vector<Frame>& frames, std::size_t nodes, const std::string& descriptor_name,
                        std::int64_t descriptor_dim, const std::string& build_options_json,
                        const std::string& map_path);

}  // namespace robohop::storage_internal
