// Retrieval indexes stored in the map file (issue 28, item 1): `robohop
// index MAP` builds the index of the map's rows (the Localizer's Eq. 2
// aggregated node descriptors, or the CLIP vectors) and stores it with a
// fingerprint of what it indexes (storage's StoredIndexBlob), so that
// `localize`, `serve`, Python and the ROS node load it instead of building
// it. OpenIndex decides whether a stored index may be used:
//  - none stored: built in memory (quietly; refused under stored=require);
//  - corrupt (its bytes or its fingerprint): refused, naming the map;
//  - foreign (another map's: other descriptors, dimension or first
//    session) or of other rows than the map's (the checksum of the indexed
//    rows): refused, naming the map: an index of another map is never used;
//  - stale (the map appended or merged since: its node, frame or session
//    count or sessions differ) or built otherwise (other layers, another
//    method asked for): built in memory with a warning, refused under
//    stored=require naming the map and what to run.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "robohop/core/map.h"
#include "robohop/localization/index.h"

namespace robohop::localization {

// The names indexes are stored under.
inline constexpr const char* kNodeIndexName = "nodes";  // Eq. 2 aggregated node descriptors (the Localizer's)
inline constexpr const char* kClipIndexName = "clip";   // CLIP vectors, normalized (text queries)

// What a stored index indexes (its fingerprint, stored as JSON beside it).
struct IndexFingerprint {
  std::string rows;                   // kNodeIndexName or kClipIndexName
  int layers = 0;                     // Eq. 2 layers of node rows (0 for CLIP)
  std::size_t nodes = 0, frames = 0;  // of the map
  std::string descriptor;             // the map's descriptor name
  int dim = 0;                        // of the indexed rows
  std::vector<std::string> sessions;  // the map's session ids, in order
  std::string method;                 // the index's ("exact" or the FAISS factory)
  std::string ToJson() const;
  // Throws robohop::Error naming `what` for text that is no fingerprint.
  static IndexFingerprint FromJson(const std::string& text, const std::string& what);
};
// The fingerprint of `map`'s rows (method left empty).
IndexFingerprint FingerprintOf(const TopologicalMap& map, const std::string& rows, int layers, int dim);

// The rows each stored index indexes: the node descriptors aggregated over
// `layers` (Eq. 2) and row-normalized, as the Localizer matches them; the
// CLIP vectors row-normalized (throws without CLIP vectors).
Matrix NodeIndexRows(const TopologicalMap& map, int layers);
Matrix ClipIndexRows(const TopologicalMap& map);

// `robohop index`: what was stored.
struct StoredIndexReport {
  std::string map, name, method;
  std::size_t rows = 0, bytes = 0;
  int dim = 0, layers = 0;
  double build_s = 0;
};
// Builds the index of `rows` (NodeIndexRows / ClipIndexRows of `map`, the
// map loaded from `map_path`) with `options` and stores it under `name` in
// the map file (read-write: holds the map's write lock meanwhile; the map's
// rows are untouched). The file must still hold `map` (its node and frame
// counts and sessions), else refused naming it.
StoredIndexReport StoreIndex(const std::string& map_path, const TopologicalMap& map, const std::string& name,
                             int layers, const Matrix& rows, const IndexOptions& options);

// The index to search `rows` of `map` with (see the header comment): the one
// stored under `name` in `map_path` when options.stored allows and it is
// current and built as asked (options.method "auto" takes any stored
// method), else one built with `options` (from_store false). `warn` gets
// the sentence that says why a stored index was not used. map_path "" or
// stored=ignore: built. Throws robohop::Error as above.
RetrievalIndex OpenIndex(const std::string& map_path, const TopologicalMap& map, const std::string& name, int layers,
                         const Matrix& rows, const IndexOptions& options,
                         const std::function<void(const std::string&)>& warn, bool* from_store = nullptr);
// OpenIndex, or none where that would be the exact kind (exact search
// needs no index, only the rows): `rows` is called only when the map file
// may hold a stored index or options ask for FAISS at this size.
std::unique_ptr<RetrievalIndex> OpenApproximateIndex(const std::string& map_path, const TopologicalMap& map,
                                                     const std::string& name, int layers,
                                                     const std::function<const Matrix&()>& rows,
                                                     const IndexOptions& options,
                                                     const std::function<void(const std::string&)>& warn,
                                                     bool* from_store = nullptr);

}  // namespace robohop::localization
