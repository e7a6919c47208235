// Private to the storage module.
#pragma once

#include <memory>
#include <string>

#include "robohop/storage/map_store.h"

namespace robohop::storage_internal {

// OpenMapStore without taking the MapWriteLock: for files private to their
// writer (SaveNewMap's partial file).
std::unique_ptr<MapStore> OpenUnlockedMapStore(const std::string& path, OpenMode mode,
                                               const MapStoreOptions& options);

// True when `path` starts with an SQLite header whose application_id is a
// robohop map's (reads its first 100 bytes; false when it cannot be read).
bool HasMapHeader(const std::string& path);

}  // namespace robohop::storage_internal
