// Private to the storage module: reading and writing the row tables of a map
// file (sessions, frames, segments, descriptors / clip, edges, stale nodes;
// the schema is described in sqlite_map_store.cc). Read* check every row and throw robohop::Error
// naming the file ("... is corrupt: ...") on the first bad one; Write* insert
// rows in the caller's transaction, many rows a statement (map_tables.cc
// InsertRows).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "robohop/core/map.h"
#include "robohop/storage/sqlite_database.h"

namespace robohop::storage_internal {

// Throws Error("map file '<path>' is corrupt: <what>").
[[noreturn]] void ThrowCorrupt(const Database& db, const std::string& what);

// Reads map.sessions from the sessions table (schema 3): ids contiguous from
// 0, each record's id 32 lower-case hex digits, its build options empty or
// JSON, its descriptor dimension in [0, 65536] (distinct ids and the
// frames' sessions are checked by Validate later).
void ReadSessions(Database& db, TopologicalMap& map);
// Appends frames 0..N-1 to map.frames; ids must be contiguous, sizes
// positive and within `limits` (max_mask_side, max_mask_pixels). With
// `with_session` (schema 3) each frame's session is read and must be one of
// map.NumSessions() (so read the sessions first); else every frame is in 0.
void ReadFrames(Database& db, TopologicalMap& map, const InputLimits& limits, bool with_session = true);
// Appends nodes and segments 0..N-1; frames must be read first. Masks must be
// empty (0x0, no counts) or of their frame's size and pass ValidateRle.
// Without `masks`, segments keep their geometry and an empty (0x0) mask.
void ReadSegments(Database& db, TopologicalMap& map, const InputLimits& limits, bool masks = true);
// How a vector row is stored: 'f32', dim little-endian floats, or 'f16',
// dim little-endian IEEE halves (MapBuildOptions::descriptor_storage
// "float16"), read back as floats.
enum class VectorDtype { kF32, kF16 };
const char* VectorDtypeName(VectorDtype dtype);  // "f32", "f16"

// Reads `rows` vectors of `dim` floats from `table` ("descriptors" or
// "clip"), each row 'f32' or 'f16' (its blob dim x 4 or dim x 2 bytes);
// rows * dim * 2 may not exceed the file's size (checked before allocating).
Matrix ReadVectors(Database& db, const std::string& table, std::int64_t dim, std::size_t rows);
// Appends the edges in insertion order (endpoints checked by Validate later);
// `with_inliers` (schema 3): types 0-2 and the inliers column, else types 0-1.
void ReadEdges(Database& db, TopologicalMap& map, bool with_inliers = true);
// Fills map.stale_nodes from the stale_nodes table (schema 3), in node order
// (nodes and sessions checked by Validate later).
void ReadStaleNodes(Database& db, TopologicalMap& map);
// Fills map.keypoints from the keypoints table (schema 2): none when the
// table is empty, else one row per frame whose blobs hold exactly `count`
// entries each (positions and segment indices checked by Validate later).
void ReadKeypoints(Database& db, TopologicalMap& map);

// Session records that are not valid to store (the rules ReadSessions
// checks, and every session's descriptor the map's): the first broken one
// as a sentence naming it, else "".
std::string SessionRecordError(const std::vector<Session>& sessions, const std::string& descriptor_name,
                               std::int64_t descriptor_dim);
// Writes `sessions` as rows 0..S-1 (INSERT OR REPLACE: a stored record is
// updated in place).
void WriteSessions(Database& db, const std::vector<Session>& sessions);
// Inserts frames [first_frame, N).
void WriteFrames(Database& db, const TopologicalMap& map, std::size_t first_frame);
// Inserts nodes and segments [first_node, N); throws on an invalid mask.
void WriteSegments(Database& db, const TopologicalMap& map, std::size_t first_node);
// Inserts rows [first_node, m.rows()) of `m` into `table` as `dtype`.
void WriteVectors(Database& db, const std::string& table, const Matrix& m, std::size_t first_node,
                  VectorDtype dtype);
// Inserts every edge not yet stored. O(E log E).
void WriteEdges(Database& db, const TopologicalMap& map);
// Replaces the stale_nodes table's rows with map.stale_nodes.
void WriteStaleNodes(Database& db, const TopologicalMap& map);
// Inserts the keypoints of frames [first_frame, N) (none when the map has none).
void WriteKeypoints(Database& db, const TopologicalMap& map, std::size_t first_frame);

}  // namespace robohop::storage_internal
