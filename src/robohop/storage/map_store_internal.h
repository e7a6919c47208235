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

}  // namespace robohop::storage_internal
