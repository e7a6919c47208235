// The SQLite implementation of MapStore. One file per map; schema version
// kMapSchemaVersion (= 3). Version 1 had no keypoints table; version 2 no
// sessions (no sessions and stale_nodes tables, no frames.session and
// edges.inliers columns, edge types 0-1 only). Older files are read as they
// are when opened read-only (without keypoints; as one session, their
// ImplicitSession, with no stale marks) and migrated in one transaction when
// opened read-write: 1 -> 2 adds the empty keypoints table; 2 -> 3 adds the
// sessions table holding the file's ImplicitSession (the record a read-only
// load gives it, computed from the file before anything changes), the
// stale_nodes table, frames.session (0) and edges.inliers (0, the edges
// table rebuilt in rowid order for its new type check).
//
//   PRAGMA application_id = 0x52484F50 ('RHOP'): marks the file as a map.
//   PRAGMA user_version   = kMapSchemaVersion: newer versions are refused,
//                           older ones are migrated as above.
//   PRAGMA page_size      = 16384 (see kPageSize).
//   metadata(key TEXT PRIMARY KEY, value TEXT)
//       descriptor_name, descriptor_dim, clip_dim (absent: no CLIP vectors),
//       build_options_json (the first session's), created_by ("robohop
//       <version>"), complete ("1" once a Save has committed; a file without
//       it is not loaded).
//   sessions(session INTEGER PRIMARY KEY (0, 1, ... in frame order),
//       id TEXT UNIQUE (32 lower-case hex digits), name TEXT, created TEXT
//       (ISO 8601 UTC or ""), source TEXT, build_options_json TEXT (empty or
//       JSON), descriptor_name TEXT, descriptor_dim INT (both the map's));
//       at least one row.
//   frames(frame_id INTEGER PRIMARY KEY, source_path TEXT, width INT, height INT,
//       session INT (a sessions row; nondecreasing in frame_id: a session's
//       frames are contiguous))
//   segments(node_id INTEGER PRIMARY KEY, frame_id INT REFERENCES frames,
//       segment_index INT, x REAL, y REAL            -- the Node
//       bbox_x, bbox_y, bbox_w, bbox_h INT, area INT, centroid_x REAL,
//       centroid_y REAL, predicted_iou REAL, stability_score REAL,
//       mask_height INT, mask_width INT,
//       rle BLOB)                                    -- the Segment; rle holds
//       the uint32 run counts, little-endian (empty for a 0x0 mask)
//   descriptors(node_id INTEGER PRIMARY KEY REFERENCES segments,
//       dtype TEXT ('f32' or 'f16'), dim INT, data BLOB)  -- dim little-endian
//       floats ('f32', dim x 4 bytes) or IEEE halves ('f16', dim x 2 bytes,
//       read back as floats); a map's rows are all of one dtype: the build
//       options' "descriptor_storage" ("float32", the default, or "float16")
//       when the file is written first, the stored rows' for an append. No
//       schema version of its own: every reader checks each row's dtype, and
//       one that knows only 'f32' refuses an 'f16' row naming the file, row
//       and dtype (never misreads it).
//   clip(same columns as descriptors, the same dtype), rows only when the map
//       has CLIP vectors
//   edges(source INT, target INT REFERENCES segments, type INT (0 intra,
//       1 inter, 2 cross-session), similarity REAL, inliers INT (the verified
//       matches of a cross-session edge, else 0), PRIMARY KEY(source, target,
//       type)); loaded in rowid (= insertion) order.
//   keypoints(frame_id INTEGER PRIMARY KEY REFERENCES frames, count INT,
//       descriptor_bytes INT, xy BLOB (count x 2 little-endian floats),
//       segment BLOB (count little-endian int32, -1: none), descriptors
//       BLOB (count x descriptor_bytes)); a row per frame, or none.
//   stale_nodes(node_id INTEGER PRIMARY KEY REFERENCES segments,
//       last_seen_session INT, stale_in_session INT (sessions rows)).
//   retrieval_indexes: optional, in any schema version (index_table.h);
//       emptied by every Save.
//
// Journal mode: rollback journal (journal_mode=DELETE, synchronous=FULL)
// rather than WAL. A map is written in a few large append-only transactions,
// where a rollback journal only copies the handful of pre-existing pages a
// transaction touches (WAL would write every new page twice), and WAL's
// benefit (cheap small commits alongside readers) buys little here. In exchange
// the file is self-contained after every commit: SaveNewMap can rename it
// with no -wal/-shm side files to carry, a map can be copied at any time, and
// a read-only open never creates side files (WAL readers need a -shm file).
// Read-write connections run with cache_spill off (see Database), so the file
// is only written at COMMIT, whose wait for readers is bounded. The one
// exception is SaveNewMap's partial file, which no reader opens and which is
// fsynced and renamed whole or discarded (OpenPartialMapStore): its journal
// lives in memory, nothing is synced by SQLite, and its cache spills
// (kPartialFilePragmas).
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <vector>

#include <nlohmann/json.hpp>

#include "robohop/core/error.h"
#include "robohop/storage/index_table.h"
#include "robohop/storage/map_store.h"
#include "robohop/storage/map_store_internal.h"
#include "robohop/storage/map_tables.h"
#include "robohop/storage/sqlite_database.h"

#ifndef ROBOHOP_VERSION
#define ROBOHOP_VERSION "unknown"
#endif

namespace robohop {
namespace {

using storage_internal::Database;
using storage_internal::FileName;
using storage_internal::Statement;
using storage_internal::Transaction;
namespace tables = storage_internal;
using Metadata = std::map<std::string, std::string>;

constexpr std::int64_t kApplicationId = 0x52484F50;  // 'RHOP'
// 16 KiB pages: a 384-float descriptor row (~1.5 KiB) or a 512-float CLIP row
// (~2 KiB) fills 4 KiB pages only 2 or 1 to a page (2634 / 6740 bytes per node
// measured for a 10k-node map), 16 KiB ones 10 or 7 (2209 / 4550 bytes/node).
constexpr int kPageSize = 16384;
constexpr std::int64_t kMaxVectorDim = 1 << 16;      // sanity bound on stored dims
// SaveNewMap's partial file: private to its writer until it is fsynced and
// renamed over the map (AtomicFile::Commit), and discarded whole when
// anything fails, so it needs neither a journal on disk nor syncs: the
// rollback journal in memory (a failed Save still rolls back), no syncs, and
// the page cache spilled into the file as it fills (no reader waits on its
// lock) at a size of 4 MiB, which measured fastest: writing a 1M-node map
// (64-d) took 2.5 CPU s at 1-4 MiB, 3.4 s at 64 MiB and 4.4 s holding every
// page until COMMIT as the shared files' cache_spill = OFF does (Database).
constexpr const char* kPartialFilePragmas =
    "PRAGMA journal_mode = MEMORY; PRAGMA synchronous = OFF; PRAGMA cache_spill = ON; PRAGMA cache_size = -4096";
constexpr const char* kTables[] = {"metadata", "frames", "segments", "descriptors", "clip", "edges"};

constexpr const char* kCreateKeypoints = R"sql(
CREATE TABLE keypoints(frame_id INTEGER PRIMARY KEY NOT NULL REFERENCES frames(frame_id),
  count INTEGER NOT NULL, descriptor_bytes INTEGER NOT NULL, xy BLOB NOT NULL, segment BLOB NOT NULL,
  descriptors BLOB NOT NULL);
)sql";

constexpr const char* kCreateSessions = R"sql(
CREATE TABLE sessions(session INTEGER PRIMARY KEY NOT NULL, id TEXT NOT NULL UNIQUE, name TEXT NOT NULL,
  created TEXT NOT NULL, source TEXT NOT NULL, build_options_json TEXT NOT NULL, descriptor_name TEXT NOT NULL,
  descriptor_dim INTEGER NOT NULL);
CREATE TABLE stale_nodes(node_id INTEGER PRIMARY KEY NOT NULL REFERENCES segments(node_id),
  last_seen_session INTEGER NOT NULL, stale_in_session INTEGER NOT NULL);
)sql";

// The edges table of schema 3, named `name`.
std::string CreateEdges(const std::string& name) {
  return "CREATE TABLE " + name + R"sql((source INTEGER NOT NULL REFERENCES segments(node_id),
  target INTEGER NOT NULL REFERENCES segments(node_id),
  type INTEGER NOT NULL CHECK(type IN (0, 1, 2)), similarity REAL NOT NULL,
  inliers INTEGER NOT NULL DEFAULT 0, PRIMARY KEY(source, target, type));
)sql";
}

constexpr const char* kCreateSchema = R"sql(
CREATE TABLE metadata(key TEXT PRIMARY KEY NOT NULL, value TEXT NOT NULL);
CREATE TABLE frames(frame_id INTEGER PRIMARY KEY NOT NULL, source_path TEXT NOT NULL,
                    width INTEGER NOT NULL, height INTEGER NOT NULL, session INTEGER NOT NULL DEFAULT 0);
CREATE TABLE segments(node_id INTEGER PRIMARY KEY NOT NULL,
  frame_id INTEGER NOT NULL REFERENCES frames(frame_id), segment_index INTEGER NOT NULL,
  x REAL NOT NULL, y REAL NOT NULL,
  bbox_x INTEGER NOT NULL, bbox_y INTEGER NOT NULL, bbox_w INTEGER NOT NULL,
  bbox_h INTEGER NOT NULL, area INTEGER NOT NULL, centroid_x REAL NOT NULL,
  centroid_y REAL NOT NULL, predicted_iou REAL NOT NULL, stability_score REAL NOT NULL,
  mask_height INTEGER NOT NULL, mask_width INTEGER NOT NULL, rle BLOB NOT NULL);
CREATE TABLE descriptors(node_id INTEGER PRIMARY KEY NOT NULL REFERENCES segments(node_id),
  dtype TEXT NOT NULL, dim INTEGER NOT NULL, data BLOB NOT NULL);
CREATE TABLE clip(node_id INTEGER PRIMARY KEY NOT NULL REFERENCES segments(node_id),
  dtype TEXT NOT NULL, dim INTEGER NOT NULL, data BLOB NOT NULL);
)sql";

// Checks the path before SQLite sees it: read-only never creates a file.
const std::string& CheckPath(const std::string& path, OpenMode mode) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (mode == OpenMode::kReadOnly)
    Require(fs::exists(status), FileName(path) + " does not exist");
  Require(!fs::is_directory(status), FileName(path) + " is a directory, not a map file");
  return path;
}

// The write lock of `path` for a read-write store that needs one.
std::unique_ptr<MapWriteLock> LockFor(const std::string& path, OpenMode mode, bool lock) {
  if (mode != OpenMode::kReadWrite || !lock) return nullptr;
  return std::make_unique<MapWriteLock>(path);
}

class SqliteMapStore final : public MapStore {
 public:
  // `partial`: SaveNewMap's partial file (OpenPartialMapStore): unlocked,
  // read-write, written with kPartialFilePragmas.
  SqliteMapStore(const std::string& path, OpenMode mode, const MapStoreOptions& options, bool partial)
      : lock_(LockFor(CheckPath(path, mode), mode, /*lock=*/!partial)),
        db_(path, mode == OpenMode::kReadOnly, options.busy_timeout_ms, options.on_wait),
        limits_(options.limits) {
    db_.Execute("PRAGMA foreign_keys = ON", "enabling foreign keys");
    if (partial) db_.Execute(kPartialFilePragmas, "setting the journal mode");  // before anything is written
    const std::int64_t app_id = db_.QueryInt("PRAGMA application_id", "reading the header");
    if (!db_.read_only() && app_id == 0) CreateSchemaIfEmpty();
    CheckIsRobohopMap();
    if (!db_.read_only() && !partial)
      db_.Execute("PRAGMA journal_mode = DELETE; PRAGMA synchronous = FULL",
                  "setting the journal mode");
  }

  TopologicalMap Load(const MapParts& parts) override;
  void Save(const TopologicalMap& map, FrameId first_new_frame) override;
  std::size_t NumStoredFrames() override {
    return static_cast<std::size_t>(db_.QueryInt("SELECT count(*) FROM frames", "counting frames"));
  }
  int SchemaVersion() override {
    return static_cast<int>(db_.QueryInt("PRAGMA user_version", "reading the header"));
  }
  std::optional<StoredIndexBlob> LoadIndexBlob(const std::string& name) override {
    Transaction tx(db_, /*write=*/false);
    return tables::ReadIndexBlob(db_, name);
  }
  std::vector<std::string> IndexBlobNames() override {
    Transaction tx(db_, /*write=*/false);
    return tables::ReadIndexBlobNames(db_);
  }
  void SaveIndexBlob(const StoredIndexBlob& blob) override {
    Require(!db_.read_only(), File() + " was opened read-only; cannot store an index in it");
    Transaction tx(db_, /*write=*/true);
    Require(db_.QueryInt("SELECT count(*) FROM metadata WHERE key = 'complete' AND value = '1'",
                         "reading metadata") > 0,
            File() + " is not a complete map; cannot store an index in it");
    tables::WriteIndexBlob(db_, blob);
    tx.Commit();
  }

 private:
  std::string File() const { return FileName(db_.path()); }
  [[noreturn]] void Corrupt(const std::string& what) const { tables::ThrowCorrupt(db_, what); }
  std::int64_t MetadataDim(const Metadata& meta, const std::string& key) const;

  void CreateSchemaIfEmpty();
  void CheckIsRobohopMap();
  void MigrateToSchema3();
  Metadata ReadMetadata();
  std::vector<Session> SessionsToSave(const TopologicalMap& map);
  void CheckAppendable(const TopologicalMap& map, std::size_t stored_frames,
                       std::size_t stored_nodes);
  void SaveMetadata(const TopologicalMap& map);
  tables::VectorDtype DtypeToSave(const TopologicalMap& map);

  std::unique_ptr<MapWriteLock> lock_;  // before db_: held while it is open
  Database db_;
  InputLimits limits_;
  // The schema of the tables as opened: the file's for a read-only open,
  // kMapSchemaVersion once a read-write open migrated it.
  int schema_ = kMapSchemaVersion;
};

void SqliteMapStore::CreateSchemaIfEmpty() {
  // Only takes effect on an empty database (and only outside a transaction).
  db_.Execute("PRAGMA page_size = " + std::to_string(kPageSize), "setting the page size");
  Transaction tx(db_, /*write=*/true);
  // Re-checked under the write lock: another process may have just created it.
  if (db_.QueryInt("SELECT count(*) FROM sqlite_master", "reading the schema") != 0 ||
      db_.QueryInt("PRAGMA user_version", "reading the header") != 0)
    return;  // a foreign or already initialized database: CheckIsRobohopMap decides
  db_.Execute(kCreateSchema, "creating the tables");
  db_.Execute(CreateEdges("edges"), "creating the tables");
  db_.Execute(kCreateKeypoints, "creating the tables");
  db_.Execute(kCreateSessions, "creating the tables");
  db_.Execute("PRAGMA application_id = " + std::to_string(kApplicationId) +
                  "; PRAGMA user_version = " + std::to_string(kMapSchemaVersion),
              "writing the header");
  tx.Commit();
}

void SqliteMapStore::CheckIsRobohopMap() {
  const std::int64_t app_id = db_.QueryInt("PRAGMA application_id", "reading the header");
  if (app_id != kApplicationId) {
    char hex[32];
    std::snprintf(hex, sizeof hex, "0x%08llX", static_cast<unsigned long long>(app_id));
    throw Error(File() + " is not a robohop map (SQLite application_id " + hex +
                ", expected 0x52484F50)");
  }
  const std::int64_t version = db_.QueryInt("PRAGMA user_version", "reading the header");
  if (version > kMapSchemaVersion)
    throw Error(File() + " was written by a newer robohop (schema " + std::to_string(version) +
                " > " + std::to_string(kMapSchemaVersion) + "); upgrade robohop to read it");
  if (version < 1)
    throw Error(File() + " is not a robohop map (schema version " + std::to_string(version) + ")");
  Statement has_table(db_, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = ?",
                      "reading the schema");
  auto found = [&](const char* table) {
    has_table.BindText(1, table);
    const bool yes = has_table.Step() && has_table.ColumnInt(0) == 1;
    has_table.Reset();
    return yes;
  };
  for (const char* table : kTables)
    Require(found(table), File() + " is not a robohop map (table '" + table + "' is missing)");
  schema_ = static_cast<int>(version);
  if (version >= 2)
    Require(found("keypoints"), File() + " is not a robohop map (table 'keypoints' is missing)");
  if (version >= 3)
    for (const char* table : {"sessions", "stale_nodes"})
      Require(found(table), File() + " is not a robohop map (table '" + table + "' is missing)");
  if (version < kMapSchemaVersion && !db_.read_only()) {
    Transaction tx(db_, /*write=*/true);
    // Re-read under the write lock: another writer may have migrated it.
    const std::int64_t now = db_.QueryInt("PRAGMA user_version", "reading the header");
    if (now == 1) db_.Execute(kCreateKeypoints, "migrating to schema 2");  // 1 -> 2: the (empty) keypoints table
    if (now <= 2) MigrateToSchema3();
    db_.Execute("PRAGMA user_version = " + std::to_string(kMapSchemaVersion), "migrating to schema 3");
    tx.Commit();
    schema_ = kMapSchemaVersion;
  }
}

void SqliteMapStore::MigrateToSchema3() {
  // The record a read-only load gives the file (Load), from its content before
  // anything changes.
  TopologicalMap old;
  tables::ReadFrames(db_, old, limits_, /*with_session=*/false);
  const auto nodes = static_cast<std::size_t>(db_.QueryInt("SELECT count(*) FROM segments", "counting nodes"));
  const Metadata meta = ReadMetadata();
  const auto text = [&](const char* key) { return meta.count(key) ? meta.at(key) : std::string(); };
  const std::int64_t dim = meta.count("descriptor_dim") ? MetadataDim(meta, "descriptor_dim") : 0;
  const Session implicit = storage_internal::ImplicitSession(old.frames, nodes, text("descriptor_name"), dim,
                                                             text("build_options_json"), db_.path());
  const char* what = "migrating to schema 3";
  db_.Execute(kCreateSessions, what);
  db_.Execute("ALTER TABLE frames ADD COLUMN session INTEGER NOT NULL DEFAULT 0", what);
  db_.Execute(CreateEdges("edges_schema3"), what);
  db_.Execute("INSERT INTO edges_schema3(source, target, type, similarity) "
              "SELECT source, target, type, similarity FROM edges ORDER BY rowid",
              what);
  db_.Execute("DROP TABLE edges; ALTER TABLE edges_schema3 RENAME TO edges", what);
  tables::WriteSessions(db_, {implicit});
}

Metadata SqliteMapStore::ReadMetadata() {
  Metadata meta;
  Statement s(db_, "SELECT key, value FROM metadata", "reading metadata");
  while (s.Step()) meta[s.ColumnText(0)] = s.ColumnText(1);
  return meta;
}

std::int64_t SqliteMapStore::MetadataDim(const Metadata& meta, const std::string& key) const {
  const auto it = meta.find(key);
  if (it == meta.end()) Corrupt("metadata '" + key + "' is missing");
  std::int64_t v = 0;
  const char* end = it->second.data() + it->second.size();
  const auto [ptr, ec] = std::from_chars(it->second.data(), end, v);
  if (ec != std::errc() || ptr != end || v < 0 || v > kMaxVectorDim)
    Corrupt("metadata '" + key + "' = '" + it->second + "' is not a valid dimension");
  return v;
}

TopologicalMap SqliteMapStore::Load(const MapParts& parts) {
  TopologicalMap map;
  {
    Transaction tx(db_, /*write=*/false);  // one consistent snapshot
    const Metadata meta = ReadMetadata();
    const auto complete = meta.find("complete");
    if (complete == meta.end() || complete->second != "1")
      throw Error(File() + " is incomplete (an interrupted build?): no save completed");
    for (const char* key : {"descriptor_name", "build_options_json"})
      if (!meta.count(key)) Corrupt(std::string("metadata '") + key + "' is missing");
    map.descriptor_name = meta.at("descriptor_name");
    map.build_options_json = meta.at("build_options_json");
    if (!map.build_options_json.empty() && !nlohmann::json::accept(map.build_options_json))
      Corrupt("metadata 'build_options_json' is not valid JSON");
    const bool sessions = schema_ >= 3;
    if (sessions) {
      tables::ReadSessions(db_, map);
      if (map.sessions.empty()) Corrupt("it has no session records (schema 3 stores at least one)");
    }
    tables::ReadFrames(db_, map, limits_, sessions);
    tables::ReadSegments(db_, map, limits_, parts.masks);
    if (parts.vectors) {
      map.descriptors =
          tables::ReadVectors(db_, "descriptors", MetadataDim(meta, "descriptor_dim"), map.NumNodes());
      if (meta.count("clip_dim"))
        map.clip = tables::ReadVectors(db_, "clip", MetadataDim(meta, "clip_dim"), map.NumNodes());
      else if (db_.QueryInt("SELECT count(*) FROM clip", "reading clip") != 0)
        Corrupt("it has CLIP rows but no 'clip_dim' metadata");
    } else {
      map.descriptors = Matrix(static_cast<Eigen::Index>(map.NumNodes()), 0);  // graph only
    }
    tables::ReadEdges(db_, map, sessions);
    if (parts.vectors && schema_ >= 2) tables::ReadKeypoints(db_, map);
    if (sessions) tables::ReadStaleNodes(db_, map);
    const std::int64_t dim = MetadataDim(meta, "descriptor_dim");
    if (!sessions)  // written before schema 3: one session, the record its migration will store
      map.sessions = {storage_internal::ImplicitSession(map.frames, map.NumNodes(), map.descriptor_name, dim,
                                                        map.build_options_json, db_.path())};
    const std::string bad = tables::SessionRecordError(map.sessions, map.descriptor_name, dim);
    if (!bad.empty()) Corrupt(bad);
    tx.Commit();
  }
  try {
    map.Validate();
  } catch (const Error& e) {
    throw Error(File() + " is inconsistent: " + e.what());
  }
  return map;
}

void SqliteMapStore::Save(const TopologicalMap& map, FrameId first_new_frame) {
  Require(!db_.read_only(), File() + " was opened read-only; cannot save to it");
  Require(first_new_frame.valid() && first_new_frame.value <= map.NumFrames(),
          "cannot save to " + File() + ": first new frame " +
              std::to_string(first_new_frame.value) + " is beyond the map's " +
              std::to_string(map.NumFrames()) + " frames");
  try {
    map.Validate();
  } catch (const Error& e) {
    throw Error("cannot save to " + File() + ": " + e.what());
  }
  Require(map.build_options_json.empty() || nlohmann::json::accept(map.build_options_json),
          "cannot save to " + File() + ": build_options_json is not valid JSON");
  // SQLite's own checks of the rows, off while they are written: the rows are
  // the validated map's (Validate above: every edge, stale mark and node
  // refers to a node or frame of the map, edge types are 0-2; WriteEdges
  // checks the types again) and the file's stored frames and nodes are the
  // map's first ones (checked below), so each foreign key and the edges'
  // CHECK(type IN (0, 1, 2)) hold; checked by SQLite they were most of the
  // time of writing millions of edges (two lookups and a temporary table for
  // the IN list a row). On again after the transaction (foreign_keys cannot
  // change inside one) for anything else this connection does.
  struct ChecksOff {
    Database& db;
    explicit ChecksOff(Database& d) : db(d) {
      db.Execute("PRAGMA foreign_keys = OFF; PRAGMA ignore_check_constraints = ON", "starting a write");
    }
    ~ChecksOff() {
      try {
        db.Execute("PRAGMA ignore_check_constraints = OFF; PRAGMA foreign_keys = ON", "ending a write");
      } catch (...) {  // no throwing from a destructor; the connection is closed after a failed Save anyway
      }
    }
  } checks_off(db_);
  Transaction tx(db_, /*write=*/true);
  const std::size_t stored_frames = NumStoredFrames();
  if (stored_frames != first_new_frame.value)
    throw Error(File() + " holds " + std::to_string(stored_frames) +
                " frames, cannot append from frame " + std::to_string(first_new_frame.value));
  const std::size_t first_node = map.FrameNodes(first_new_frame).first.value;
  const auto stored_nodes =
      static_cast<std::size_t>(db_.QueryInt("SELECT count(*) FROM segments", "counting nodes"));
  if (stored_nodes != first_node)
    throw Error(File() + " holds " + std::to_string(stored_nodes) + " nodes, but the map to save has " +
                std::to_string(first_node) + " in its first " + std::to_string(stored_frames) +
                " frames");
  CheckAppendable(map, stored_frames, stored_nodes);
  tables::WriteSessions(db_, SessionsToSave(map));
  tables::WriteFrames(db_, map, first_new_frame.value);
  tables::WriteSegments(db_, map, first_node);
  const tables::VectorDtype dtype = DtypeToSave(map);
  tables::WriteVectors(db_, "descriptors", map.descriptors, first_node, dtype);
  if (map.clip) tables::WriteVectors(db_, "clip", *map.clip, first_node, dtype);
  tables::WriteEdges(db_, map);
  tables::WriteKeypoints(db_, map, first_new_frame.value);
  tables::WriteStaleNodes(db_, map);
  tables::DropIndexBlobs(db_);  // what a stored index indexed has changed
  SaveMetadata(map);
  tx.Commit();
}

tables::VectorDtype SqliteMapStore::DtypeToSave(const TopologicalMap& map) {
  // The stored rows' dtype: an append (map --append, merge --into) writes as
  // the file was written.
  Statement first(db_, "SELECT dtype FROM descriptors ORDER BY node_id LIMIT 1", "reading descriptors");
  if (first.Step()) return first.ColumnText(0) == "f16" ? tables::VectorDtype::kF16 : tables::VectorDtype::kF32;
  // A file without rows: the map's build options (MapBuildOptions::descriptor_storage).
  if (map.build_options_json.empty()) return tables::VectorDtype::kF32;
  const nlohmann::json options = nlohmann::json::parse(map.build_options_json);  // accepted by Save
  const auto it = options.is_object() ? options.find("descriptor_storage") : options.end();
  if (it == options.end()) return tables::VectorDtype::kF32;
  if (it->is_string() && *it == "float16") return tables::VectorDtype::kF16;
  if (it->is_string() && *it == "float32") return tables::VectorDtype::kF32;
  throw Error("cannot save to " + File() + ": build option descriptor_storage is " + it->dump() +
              ", not \"float32\" or \"float16\"");
}

std::vector<Session> SqliteMapStore::SessionsToSave(const TopologicalMap& map) {
  TopologicalMap stored;
  tables::ReadSessions(db_, stored);
  const std::size_t kept = stored.sessions.size();
  std::vector<Session> records = map.sessions;
  if (records.empty()) {  // one session without a record: the file's, or a new one
    if (kept > 1)
      throw Error("cannot save to " + File() + ": it stores " + std::to_string(kept) +
                  " sessions but the map to save has no session records");
    records = kept == 1 ? stored.sessions : std::vector<Session>{ImplicitSession(map, db_.path())};
  } else {
    if (records.size() < kept)
      throw Error("cannot save to " + File() + ": it stores " + std::to_string(kept) +
                  " sessions but the map to save has " + std::to_string(records.size()));
    for (std::size_t i = 0; i < kept; ++i)
      if (records[i].id != stored.sessions[i].id)
        throw Error("cannot save to " + File() + ": its session " + std::to_string(i) + " is " +
                    stored.sessions[i].id + " but the map to save has " + records[i].id +
                    " there (stored sessions are kept in their order; new ones follow them)");
  }
  const std::string bad = tables::SessionRecordError(records, map.descriptor_name, map.descriptors.cols());
  if (!bad.empty()) throw Error("cannot save to " + File() + ": " + bad);
  return records;
}

void SqliteMapStore::CheckAppendable(const TopologicalMap& map, std::size_t stored_frames,
                                     std::size_t stored_nodes) {
  if (stored_frames == 0) return;
  const Metadata meta = ReadMetadata();
  const std::string name = meta.count("descriptor_name") ? meta.at("descriptor_name") : "";
  const std::int64_t dim = stored_nodes > 0 ? MetadataDim(meta, "descriptor_dim") : map.descriptors.cols();
  if (name != map.descriptor_name || dim != map.descriptors.cols())
    throw Error(File() + " stores descriptors '" + name + "' of dim " + std::to_string(dim) +
                "; cannot append a map with descriptors '" + map.descriptor_name + "' of dim " +
                std::to_string(map.descriptors.cols()));
  const bool stored_keypoints = db_.QueryInt("SELECT count(*) FROM keypoints", "reading keypoints") != 0;
  if (stored_keypoints != !map.keypoints.empty())
    throw Error(File() + (stored_keypoints ? " stores keypoints; cannot append a map without them"
                                           : " stores no keypoints; cannot append a map with them"));
  if (stored_nodes == 0) return;
  const bool stored_clip = meta.count("clip_dim") != 0;
  if (stored_clip != map.clip.has_value() ||
      (stored_clip && MetadataDim(meta, "clip_dim") != map.clip->cols()))
    throw Error(File() + (stored_clip ? " stores CLIP vectors of dim " + meta.at("clip_dim")
                                      : std::string(" stores no CLIP vectors")) +
                "; cannot append a map with " +
                (map.clip ? "CLIP vectors of dim " + std::to_string(map.clip->cols())
                          : std::string("none")));
}

void SqliteMapStore::SaveMetadata(const TopologicalMap& map) {
  Statement put(db_, "INSERT OR REPLACE INTO metadata(key, value) VALUES(?, ?)", "writing metadata");
  const std::pair<const char*, std::string> rows[] = {
      {"descriptor_name", map.descriptor_name},
      {"descriptor_dim", std::to_string(map.descriptors.cols())},
      {"build_options_json", map.build_options_json},
      {"complete", "1"}};
  for (const auto& [key, value] : rows) {
    put.BindText(1, key);
    put.BindText(2, value);
    put.Step();
    put.Reset();
  }
  if (map.clip) {
    put.BindText(1, "clip_dim");
    put.BindText(2, std::to_string(map.clip->cols()));
    put.Step();
    put.Reset();
  } else {
    db_.Execute("DELETE FROM metadata WHERE key = 'clip_dim'", "writing metadata");
  }
  db_.Execute("INSERT OR IGNORE INTO metadata(key, value) VALUES('created_by', 'robohop " +
                  std::string(ROBOHOP_VERSION) + "')",
              "writing metadata");
}

}  // namespace

std::unique_ptr<MapStore> OpenMapStore(const std::string& path, OpenMode mode,
                                       const MapStoreOptions& options) {
  RequireValid(options, "OpenMapStore('" + path + "')");
  return std::make_unique<SqliteMapStore>(path, mode, options, /*partial=*/false);
}

namespace storage_internal {
bool HasMapHeader(const std::string& path) {
  // SQLite file format: a 16-byte magic string, the application_id as a
  // big-endian 32-bit integer at offset 68.
  unsigned char header[100] = {};
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  const std::size_t n = std::fread(header, 1, sizeof header, f);
  std::fclose(f);
  if (n < sizeof header || std::memcmp(header, "SQLite format 3", 16) != 0) return false;
  const std::int64_t app_id = (std::int64_t{header[68]} << 24) | (header[69] << 16) | (header[70] << 8) | header[71];
  return app_id == kApplicationId;
}

std::unique_ptr<MapStore> OpenPartialMapStore(const std::string& path) {
  return std::make_unique<SqliteMapStore>(path, OpenMode::kReadWrite, MapStoreOptions{}, /*partial=*/true);
}
}  // namespace storage_internal

}  // namespace robohop
