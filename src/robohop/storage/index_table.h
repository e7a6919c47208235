// Private to the storage module: the retrieval_indexes table (issue 28),
// the blobs `robohop index` stores beside a map (MapStore::SaveIndexBlob):
//   retrieval_indexes(name TEXT, chunk INT (0, 1, ...), fingerprint TEXT,
//       bytes BLOB (at most kIndexChunkBytes), PRIMARY KEY(name, chunk))
// Optional: created by the first SaveIndexBlob; a file without it has no
// stored index, and every schema version may hold it (no version bump:
// older robohop builds read such a file as before and ignore the table; an
// index they leave behind after appending is told stale by its fingerprint).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "robohop/storage/map_store.h"
#include "robohop/storage/sqlite_database.h"

namespace robohop::storage_internal {

inline constexpr std::size_t kIndexChunkBytes = std::size_t{64} << 20;

bool HasIndexTable(Database& db);
// The blob named `name`, none when the table or the name is absent. Throws
// (naming the file, "is corrupt") for chunks that are not 0..n-1 or disagree
// on the fingerprint, or a blob larger than the file.
std::optional<StoredIndexBlob> ReadIndexBlob(Database& db, const std::string& name);
std::vector<std::string> ReadIndexBlobNames(Database& db);
// Replaces the blob of blob.name (inside the caller's transaction).
void WriteIndexBlob(Database& db, const StoredIndexBlob& blob);
// Removes every stored blob (a Save changed what they index).
void DropIndexBlobs(Database& db);

}  // namespace robohop::storage_internal
