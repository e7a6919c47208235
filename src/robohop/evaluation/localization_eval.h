// Segment-level localization evaluation (RoboHop Sec. IV-A.2, GPCampus):
// a map sequence and a query sequence of the same route; a query segment is
// correct when its best map node lies within `radius` frames of the query's
// own index; image-level Recall@1 votes the localized frame.
#pragma once

#include <optional>
#include <vector>

#include "robohop/core/fields.h"
#include "robohop/localization/index.h"
#include "robohop/mapping/map_builder.h"

namespace robohop {

struct LocalizationEvalOptions {
  MapBuildOptions build;           // the same for map and query
  int radius = 5;                  // frames, >= 0
  std::vector<int> layers{0, 1, 2};  // each in [0, 8], at least one
  // Inter-image edge settings to evaluate: false = intra edges only (each
  // query image alone), true = map inter edges and query-sequence inter edges.
  std::vector<bool> inter{false, true};
  // Threshold sweep (paper Fig. "node-level localization"): when non-empty
  // it replaces `inter`, one setting per entry, in the given order:
  // std::nullopt = no inter-image edges (as inter == false); a value theta =
  // inter-image edges of Eq. 1 with that threshold on both the map and the
  // query sequence, with build.graph's window, fallback edge and close_loop
  // (the fallback is kept so that the graphs stay connected at high theta).
  // Eq. 1 keeps each segment's argmax above theta, so a lower theta only adds
  // edges: a falling list adds inter edges incrementally. Each in [-1, 1].
  std::vector<std::optional<float>> inter_thresholds;
  // Keypoint verification of each query (LocalizerOptions::verify_frames):
  // its this many most voted frames are matched with its keypoints; the
  // best verified frame is its image-level answer and its linked segments
  // are matched to that frame's nodes. 0 (off) or [1, 100]; needs
  // build.keypoints.
  int verify_frames = 0;
  // The map search (issue 28): exact, or a FAISS index of each layer
  // count's map descriptors (--index FACTORY, --nprobe; localization/index.h).
  localization::IndexOptions index;

  // The fields, once (core/fields.h); the CLI's --radius, --layers,
  // --inter (on, off or both), --inter-thresholds (none or a theta each) and
  // --verify-frames derive from it. `build` is declared by MapBuildOptions
  // and derived on its own (the CLI's AddBuildFlags, unprefixed), so it is no
  // group here.
  template <class V>
  void Describe(V& v) {
    v(radius, {.name = "radius", .range = fields::AtLeast(0), .unit = "frames",
               .doc = "a query segment is correct when its best map node lies within this many frames"});
    v(layers, {.name = "layers", .range = fields::In(0, 8), .doc = "Eq. 2 aggregation layer counts to evaluate"});
    v(inter, {.name = "inter", .doc = "inter-image edges: on, off or both (one setting each)", .every = "both"});
    v(inter_thresholds, {.name = "inter_thresholds", .range = fields::In(-1, 1),
                         .doc = "sweep: inter-image edges by Eq. 1 at each theta, e.g. none,0.95,0.9,0.85,0.8 "
                                "(none = no inter edges); replaces --inter"});
    v(verify_frames, {.name = "verify_frames", .range = fields::In(0, 100), .unit = "frames",
                      .doc = "keypoint verification of each query's most voted map frames (0: off; needs "
                             "--keypoints)"});
    v.Group("index", index);
  }
  // build's own checks, the declared ranges (each layer count, each
  // threshold), then: at least one layer count; a setting (inter or
  // inter_thresholds); verify_frames needs build.keypoints.
  bool IsValid(std::string* error) const;
};

struct LocalizationEvalRow {
  int layers = 0;
  bool inter = false;
  // Eq. 1 theta of the inter edges (the sweep's value, or build.graph's
  // inter_threshold under `inter`); std::nullopt when inter is false.
  std::optional<float> inter_threshold;
  std::size_t map_inter_edges = 0;    // inter edges of the map graph
  std::size_t query_inter_edges = 0;  // inter edges of the query-sequence graph
  double segment_recall_at_1 = 0;  // fraction of query segments correct
  double image_recall_at_1 = 0;    // fraction of query images correct
  std::size_t query_segments = 0;
  std::size_t query_images = 0;
  std::size_t verified_images = 0;  // queries whose frame keypoint verification chose (verify_frames > 0)
};

// Evaluates already processed sequences (observations at the same size).
// Rows: for each setting (inter_thresholds if given, else inter), for each
// entry of `layers`, in order. The map's and the query's aggregation is
// computed once per setting, up to the largest layer count.
std::vector<LocalizationEvalRow> EvaluateLocalization(const std::vector<FrameObservation>& map_frames,
                                                      const std::vector<FrameObservation>& queries,
                                                      const LocalizationEvalOptions& options);

}  // namespace robohop
