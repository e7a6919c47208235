// Localization by node retrieval (RoboHop Sec. III-C): every query segment's
// aggregated descriptor is matched against all aggregated map nodes; matches
// above a threshold localize it, and the query image is localized to the map
// frame that gets the most votes.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "robohop/core/fields.h"
#include "robohop/core/map.h"
#include "robohop/graph/graph_options.h"
#include "robohop/localization/index.h"
#include "robohop/mapping/map_builder.h"

namespace robohop {

struct LocalizerOptions {
  // Graph-convolution layers (Eq. 2) applied on the map and on each query.
  int layers = 2;  // [0, 8]
  // A query segment is localized when its best match has cosine similarity
  // above this. [-1, 1]. Aggregated descriptors are similar overall (Eq. 2
  // averages neighbours), so the default is high: for classical-v1 at 2
  // layers on Gardens Point day_right vs day_left, 0.97 keeps ~85% of the
  // matches that are within 5 frames of the truth, at ~84% precision
  // (~80% with no threshold).
  float match_threshold = 0.97f;
  // Aggregate over the query sequence with its inter-image edges (Eq. 1 with
  // `query_graph`'s window and threshold) instead of each image alone.
  bool query_sequence = false;
  // Edge options used for the query graph(s).
  GraphOptions query_graph;
  // Keypoint matching for a query sequence whose query_graph.association
  // needs keypoints (the queries then carry them, processed as the map was).
  keypoints::KeypointOptions keypoints;
  // Keypoint verification (localization/verification.h): this many frames
  // with the most votes are matched with the query's keypoints, the one
  // with the most verified matches becomes the query's frame, and query
  // segments linked to its segments are matched to them. 0 (off) or
  // [1, 100]; needs a map and queries with keypoints (`keypoints`).
  int verify_frames = 0;
  // The whole-map retrieval (localization/index.h): exact below
  // index.auto_threshold_nodes nodes, else a FAISS index (--index FACTORY),
  // the one the map file stores (robohop index) when it is current.
  localization::IndexOptions index;

  // The fields a front end sets, once (core/fields.h). query_graph and
  // keypoints are not among them: they are the map's own (its build
  // options; LocalizerOptionsForMap), so that queries are associated and
  // matched as the map's frames were.
  template <class V>
  void Describe(V& v) {
    v(layers, {.name = "layers", .range = fields::In(0, 8), .unit = "layers",
               .doc = "Eq. 2 aggregation layers on the map and on each query"});
    v(match_threshold, {.name = "match_threshold", .range = fields::In(-1, 1), .unit = "cosine",
                        .doc = "a query segment matches when its best node is more similar than this "
                               "(default per descriptor: classical 0.97, dinov2/dino 0.85, clip 0.92)",
                        .alias = "threshold"});
    v(query_sequence, {.name = "query_sequence",
                       .doc = "the queries are one sequence: aggregate over it with inter-image edges",
                       .alias = "sequence"});
    v(verify_frames, {.name = "verify_frames", .range = fields::In(0, 100), .unit = "frames",
                      .doc = "keypoint-verify this many most voted frames (0: off; needs a map with keypoints)"});
    v.Group("index", index);
  }
  // The declared ranges, then: verify_frames needs keypoints; query_graph
  // and keypoints valid.
  bool IsValid(std::string* error) const;
};

struct NodeMatch {
  std::uint32_t query_segment = 0;  // index of the segment in its query image
  NodeId node;                      // best map node
  FrameId frame;                    // the node's frame
  float similarity = 0.f;
};

struct QueryLocalization {
  std::string path;
  std::optional<FrameId> frame;   // the voted map frame, none if nothing matched
  int votes = 0;                  // matches voting for `frame`
  int segments = 0;               // segments in the query image
  std::vector<NodeMatch> matches; // matches above the threshold (and keypoint-verified ones)
  int verified_matches = 0;       // keypoint matches verifying `frame` (verify_frames > 0)
  // The session `frame` belongs to (issue 26): its index in the map's
  // sessions, and the id and name its record gives ("" for a map without
  // session records); unset when not localized.
  std::optional<std::uint32_t> session;
  std::string session_id, session_name;
};

// `base` adapted to a map built with `build` (what `localize` and the
// viewer's /api/localize use): match_threshold = `threshold`, or else the
// map's describer's DefaultMatchThreshold; query graphs built with the map's
// graph options, without loop closing (a query is no loop).
LocalizerOptions LocalizerOptionsForMap(const MapBuildOptions& build, LocalizerOptions base,
                                        std::optional<float> threshold = std::nullopt);

class Localizer {
 public:
  // Aggregates the map's descriptors once (O(layers * (N + E) * D)) and
  // makes the whole-map index of them (options.index): with `map_path` (the
  // file `map` was loaded from) the index `robohop index` stored there when
  // it is current (localization/stored_index.h OpenIndex; `warn` gets why
  // not), else built. Throws robohop::Error on invalid options, an empty
  // map, verify_frames on a map without keypoints, or a stored index that
  // is refused (corrupt, another map's, or stale under index.stored
  // require).
  Localizer(const TopologicalMap& map, const LocalizerOptions& options, const std::string& map_path = "",
            const std::function<void(const std::string&)>& warn = {});
  ~Localizer();
  Localizer(Localizer&&) noexcept;

  // Localizes processed query images (from FrameProcessor at the map's size).
  std::vector<QueryLocalization> Localize(const std::vector<FrameObservation>& queries) const;

  const Matrix& MapDescriptors() const { return map_h_; }  // aggregated, normalized
  // "exact" (the GEMM of retrieval.h) or the FAISS factory searched, and
  // whether that index came from the map file.
  std::string IndexMethod() const;
  bool IndexFromStore() const { return index_from_store_; }

 private:
  const TopologicalMap& map_;
  LocalizerOptions options_;
  Matrix map_h_;
  std::unique_ptr<localization::RetrievalIndex> index_;  // none: exact on map_h_
  bool index_from_store_ = false;
};

// Aggregated, row-normalized descriptors of a query: each observation's
// own Delaunay graph (or intra-mode of `graph`), plus inter-image edges over
// the sequence when `sequence` is true (matching keypoints with `keypoints`
// when graph.association needs them). Returns one matrix over all segments
// of all observations, in order.
Matrix AggregateQueries(const std::vector<FrameObservation>& queries, const GraphOptions& graph,
                        bool sequence, int layers, const keypoints::KeypointOptions& keypoints = {});

// All layers 0..layers of the same (row-normalized).
std::vector<Matrix> AggregateQueriesAllLayers(const std::vector<FrameObservation>& queries,
                                              const GraphOptions& graph, bool sequence,
                                              int layers, const keypoints::KeypointOptions& keypoints = {});

// The map frame with most votes among matches (ties: larger similarity sum).
std::optional<FrameId> VoteFrame(const std::vector<NodeMatch>& matches, int* votes = nullptr);

// True for a map of the caller's own descriptors (descriptor "npy":
// Python's MapBuilder.add_frame(..., descriptors=), `map --descriptor
// npy`): no describer can describe a query image alone as its frames were.
bool HasOwnDescriptors(const TopologicalMap& map);

// The error for query descriptors of another dimension than the map's
// nodes' (the Localizer's and the Navigator's, one message): `who` ("the
// localizer", "navigator"), both dimensions (`map_dim`: its node
// descriptors'; query_dim < 0: an image given alone, to be described), and
// what to do. A map of the caller's own descriptors (HasOwnDescriptors) can
// only be matched by the same kind of descriptors, so it says to pass them
// with the frame's masks (`own_call`, e.g. "Navigator.step(masks,
// descriptors)"); any other map names its describer, which describes
// images given alone.
std::string DescriptorDimensionMessage(const std::string& who, long query_dim, long map_dim,
                                       const TopologicalMap& map, const std::string& own_call);

}  // namespace robohop
