// Map files: one SQLite database per map (like COLMAP's), behind an
// interface. Tables: metadata (schema version, options, descriptor name,
// a completeness flag), frames, segments (RLE blobs), descriptors (typed
// blobs with dtype and dimension, checked on read), clip, edges.
#pragma once

#include <memory>
#include <string>

#include "robohop/core/map.h"

namespace robohop {

// Schema version written by this build; maps with a newer one are refused.
inline constexpr int kMapSchemaVersion = 1;

// A MapStore is used from one thread at a time (one SQLite connection).
class MapStore {
 public:
  virtual ~MapStore() = default;
  // Loads and validates the whole map. Throws robohop::Error naming the file
  // when it is not a robohop map, is corrupt, is incomplete, or has a newer
  // schema. Edges come back in the order they were first stored. O(file size).
  virtual TopologicalMap Load() = 0;
  // Writes `map` in one transaction. Rows of frames >= `first_new_frame` and
  // every edge not yet stored are inserted; frames below it must already be
  // stored unchanged (appending never recomputes old frames). On any error
  // the transaction rolls back and the file is left as before.
  virtual void Save(const TopologicalMap& map, FrameId first_new_frame) = 0;
  // Number of frames stored (0 for a new file).
  virtual std::size_t NumStoredFrames() = 0;
};

enum class OpenMode { kReadOnly, kReadWrite };

struct MapStoreOptions {
  // Milliseconds to wait for a lock held by another connection before failing
  // with an Error that says the file is locked; > 0.
  int busy_timeout_ms = 5000;

  bool IsValid(std::string* error) const;
};

// Opens an existing map (kReadOnly / kReadWrite) or creates one (kReadWrite
// on a missing path). Throws robohop::Error naming the file.
// kReadOnly never creates or modifies a file. A segment whose mask is empty
// (0x0, no counts) is stored and loaded as such; any other mask must satisfy
// ValidateRle.
std::unique_ptr<MapStore> OpenMapStore(const std::string& path, OpenMode mode);
std::unique_ptr<MapStore> OpenMapStore(const std::string& path, OpenMode mode,
                                       const MapStoreOptions& options);

// Convenience: OpenMapStore(path, kReadOnly)->Load().
TopologicalMap LoadMap(const std::string& path);

// Writes a complete new map file atomically: into `path`.partial, then
// renamed over `path`, so an interrupted write never leaves a loadable file.
void SaveNewMap(const TopologicalMap& map, const std::string& path);

}  // namespace robohop
