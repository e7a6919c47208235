// Private to the storage module.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "robohop/storage/map_store.h"

namespace robohop::storage_internal {

// A read-write store of SaveNewMap's partial file, private to its writer
// (so without the MapWriteLock) and made durable by its fsync before the
// rename: written without a journal on disk and without syncs, its page
// cache spilled into the file as it fills (sqlite_map_store.cc,
// kPartialFilePragmas). Default MapStoreOptions.
std::unique_ptr<MapStore> OpenPartialMapStore(const std::string& path);

// True when `path` starts with an SQLite header whose application_id is a
// robohop map's (reads its first 100 bytes; false when it cannot be read).
bool HasMapHeader(const std::string& path);

// ImplicitSession from its parts (what a file without session records holds:
// frames, node count, metadata), for the loader and the schema-3 migration.
Session ImplicitSession(const std::vector<Frame>& frames, std::size_t nodes, const std::string& descriptor_name,
                        std::int64_t descriptor_dim, const std::string& build_options_json,
                        const std::string& map_path);

}  // namespace robohop::storage_internal
