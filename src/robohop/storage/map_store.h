// Map files: one SQLite database per map (like COLMAP's), behind an
// interface. Tables: metadata (schema version, options, descriptor name,
// a completeness flag), sessions, frames (each in one session), segments
// (RLE blobs), descriptors (typed blobs with dtype and dimension, checked on
// read), clip, edges (intra, inter, cross-session with inliers), keypoints,
// stale node marks.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "robohop/core/atomic_file.h"
#include "robohop/core/limits.h"
#include "robohop/core/map.h"

namespace robohop {

// Schema version written by this build; maps with a newer one are refused.
// 2 added the keypoints table; 3 the sessions (a sessions table, a session
// per frame, cross-session edges with inliers, stale node marks). Older
// files are read as they are and migrated when opened read-write.
inline constexpr int kMapSchemaVersion = 3;

// What Load reads. Commands that need only the graph (plan, info) leave out
// the masks (segments keep their geometry: bbox, area, centroid; the mask
// is empty, 0x0) and the vectors (descriptors become NumNodes() x 0, no CLIP
// vectors), which are most of a map file.
struct MapParts {
  bool masks = true;
  bool vectors = true;
};

// A blob stored beside the map (issue 28: the retrieval indexes `robohop
// index` builds, localization/stored_index.h), by name, with a fingerprint
// text saying what it was made of. The store does not read either: the
// owner checks the fingerprint against the map it loaded.
struct StoredIndexBlob {
  std::string name, fingerprint;
  std::vector<std::uint8_t> bytes;
};

// A MapStore is used from one thread at a time (one SQLite connection).
class MapStore {
 public:
  virtual ~MapStore() = default;
  // Loads and validates the whole map. Throws robohop::Error naming the file
  // when it is not a robohop map, is corrupt, is incomplete, or has a newer
  // schema. Edges come back in the order they were first stored. `sessions`
  // always holds at least one record: a file written before schema 3 loads
  // as its ImplicitSession. O(file size).
  virtual TopologicalMap Load(const MapParts& parts) = 0;
  TopologicalMap Load() { return Load(MapParts{}); }
  // Writes `map` in one transaction. Rows of frames >= `first_new_frame` and
  // every edge not yet stored are inserted; frames below it must already be
  // stored unchanged (appending never recomputes old frames). Sessions: a
  // map without records (`sessions` empty) is stored as one session, the
  // file's own record when it has one, else its ImplicitSession; a map with
  // records must begin with the stored ones (same ids; their other fields
  // are rewritten), later ones are added. Every record needs a 32-hex-digit
  // id, build options that are empty or JSON, and the map's descriptor name
  // and dimension. Stale marks are replaced by the map's. Every stored
  // index blob is dropped (what it indexed changed). On any error
  // the transaction rolls back and the file is left as before.
  virtual void Save(const TopologicalMap& map, FrameId first_new_frame) = 0;
  // The stored blob named `name`, none when the file holds none (a file
  // without the table: any written before issue 28 or never indexed).
  // Throws robohop::Error naming the file when its chunks are damaged.
  virtual std::optional<StoredIndexBlob> LoadIndexBlob(const std::string& name) = 0;
  // Every stored blob's name, sorted.
  virtual std::vector<std::string> IndexBlobNames() = 0;
  // Stores `blob` in one transaction, replacing the one of its name (the
  // map's rows are untouched). Needs a read-write store of a complete map.
  virtual void SaveIndexBlob(const StoredIndexBlob& blob) = 0;
  // Number of frames stored (0 for a new file).
  virtual std::size_t NumStoredFrames() = 0;
  // The file's schema version: what wrote it, for a read-only open (an
  // older file is read as it is); kMapSchemaVersion once a read-write open
  // has migrated it.
  virtual int SchemaVersion() = 0;
};

enum class OpenMode { kReadOnly, kReadWrite };

// The exclusive right to write the map file at `map_path`, among all robohop
// processes and threads: an advisory flock(2) on "<map_path>.lock", a file
// that records the holder's pid and is removed on release (a killed holder's
// lock is released by the kernel). Taking it never waits: while another holds
// it the constructor throws an Error naming the map, the holder's pid and the
// lock file. Readers need no lock (SQLite's own locks keep their snapshot).
class MapWriteLock {
 public:
  explicit MapWriteLock(const std::string& map_path);
  ~MapWriteLock();
  MapWriteLock(const MapWriteLock&) = delete;
  MapWriteLock& operator=(const MapWriteLock&) = delete;
  const std::string& map_path() const { return map_path_; }

 private:
  std::string map_path_, lock_path_;
  int fd_ = -1;
};

struct MapStoreOptions {
  // Milliseconds to wait for SQLite's lock held by another connection (a
  // reader's open transaction while committing, a commit while reading)
  // before failing with an Error that says what was waited for; > 0.
  int busy_timeout_ms = 5000;
  // Called once per wait that lasts over a second, with a sentence naming the
  // file, what is waited for and for how long at most (e.g. printed by the
  // CLI); may be empty.
  std::function<void(const std::string&)> on_wait;
  // Bounds on what a map file may claim (frame and mask sizes), checked
  // before allocating; vector tables may not claim more bytes than the file.
  InputLimits limits;

  bool IsValid(std::string* error) const;
};

// Opens an existing map (kReadOnly / kReadWrite) or creates one (kReadWrite
// on a missing path). Throws robohop::Error naming the file.
// kReadWrite holds the map's MapWriteLock for the store's lifetime (so it is
// refused at once while another writer works on the map).
// kReadOnly never creates a file and changes one only to roll back a hot
// journal left by a killed writer (restoring its last committed state, as
// any SQLite read-write open would); when the file or its folder is not
// writable it throws an Error saying so and how to recover. A segment whose
// mask is empty (0x0, no counts) is stored and loaded as such; any other mask
// must satisfy ValidateRle.
std::unique_ptr<MapStore> OpenMapStore(const std::string& path, OpenMode mode);
std::unique_ptr<MapStore> OpenMapStore(const std::string& path, OpenMode mode,
                                       const MapStoreOptions& options);

// The session record of a map that has none (a file written before schema
// 3, or a map made in memory, `sessions` empty, when first stored): id = the
// FNV-1a 128-bit hash (32 hex digits) of the map's descriptor name, build
// options JSON, frames (source path, width, height, in order) and node
// count, so a read-only load, every later load and the migration of the
// same file give the same id (the migration stores it, so frames appended
// later do not change it); name = the stem of the map file's name
// ("day_left" for "runs/day_left.db"; a SaveNewMap partial file's name is
// that of the map it becomes); created and source "" (unknown); the map's
// build options, descriptor name and dimension (descriptors.cols()).
Session ImplicitSession(const TopologicalMap& map, const std::string& map_path);

// Convenience: OpenMapStore(path, kReadOnly)->Load(parts).
TopologicalMap LoadMap(const std::string& path, const MapParts& parts = {});

// Throws unless SaveNewMap(map, path, existing) may write at `path`: nothing
// is there (lstat), or (kReplace only) a regular file that is a robohop map
// (an SQLite header with the map's application_id). A symbolic link (even to
// a map), a directory, a device, a FIFO, a socket or a file that is not a map
// is refused naming `path`, what it is, and the rule; with kKeep any existing
// path is refused ("'<path>' exists; pass --overwrite (Python:
// overwrite=True) to replace it"). Reads at most the file's first 100 bytes.
void CheckNewMapPath(const std::string& path, AtomicFile::Existing existing);

// Writes a complete new map file atomically (AtomicFile): into a partial
// file unique to this call, renamed to `path` at the end, so an interrupted
// write never leaves a loadable file and never touches `path`. `path` is
// checked first and again just before the rename (CheckNewMapPath): only a
// map is ever replaced. `existing`: kReplace renames over a map at `path`
// (--overwrite); kKeep refuses with an Error when one is there (or appears
// by the rename), leaving it intact. Holds the map's
// MapWriteLock meanwhile: the first form takes it (refused while another
// writer holds it), the second is given it. Partial files of `path` left by
// killed writers are removed.
void SaveNewMap(const TopologicalMap& map, const std::string& path,
                AtomicFile::Existing existing = AtomicFile::Existing::kReplace);
void SaveNewMap(const TopologicalMap& map, const MapWriteLock& lock,
                AtomicFile::Existing existing);

}  // namespace robohop
