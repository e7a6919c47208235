// Options for building the map's edges (RoboHop Sec. III-A, "Edges").
#pragma once

#include <array>
#include <span>
#include <string>

#include "robohop/core/fields.h"

namespace robohop {

enum class IntraMode {
  kDelaunay,  // Delaunay triangulation of segment centroids (paper default)
  kComplete,  // every pair of segments in an image ("Intra-All")
};
// Their names (core/fields.h): the first of a value is its own, the paper's
// "intra-dt" / "intra-all" are read as the same.
inline constexpr std::array<fields::EnumName<IntraMode>, 4> kIntraModeNames{
    {{IntraMode::kDelaunay, "delaunay"},
     {IntraMode::kComplete, "complete"},
     {IntraMode::kDelaunay, "intra-dt"},
     {IntraMode::kComplete, "intra-all"}}};
constexpr std::span<const fields::EnumName<IntraMode>> EnumNames(IntraMode) { return kIntraModeNames; }

// How inter-image edges are found between two frames of the window.
enum class Association {
  kDescriptor,  // Eq. 1 on the node descriptors (the paper)
  kKeypoints,   // segments sharing verified keypoint matches (keypoints/keypoints.h)
  kEither,      // an edge when either finds it (the union)
  kBoth,        // an Eq. 1 edge only when its two segments are keypoint-linked too
};
inline constexpr std::array<fields::EnumName<Association>, 4> kAssociationNames{
    {{Association::kDescriptor, "descriptor"},
     {Association::kKeypoints, "keypoints"},
     {Association::kEither, "either"},
     {Association::kBoth, "both"}}};
constexpr std::span<const fields::EnumName<Association>> EnumNames(Association) { return kAssociationNames; }

struct GraphOptions {
  IntraMode intra_mode = IntraMode::kDelaunay;
  // Inter-image edges join frames t and t' with t'-t in [1, inter_window].
  int inter_window = 3;
  // Eq. 1 similarity threshold theta on h_i . h_j, in [-1, 1].
  // Default 0.95 is tuned for the built-in classical-v1 descriptor: on
  // Gardens Point day_left 86% of its edges join segments whose centroids
  // move < 30 px between frames (73% at 0.9), with 0.63 edges per node.
  float inter_threshold = 0.95f;
  // When frames t and t+1 get no Eq. 1 edge, keep their single best pair.
  bool fallback_edge = true;
  // Also associate the last frame with the first ones (panoramas split into
  // frames), with the same window and threshold.
  bool close_loop = false;
  // No threshold: every segment gets an edge to its argmax in each frame of
  // the window (the paper's DA-All baseline).
  bool associate_all = false;
  // Descriptor association (Eq. 1), keypoint association, or both
  // combined; anything but kDescriptor needs the map's keypoints
  // (MapBuildOptions::keypoints). associate_all applies to the descriptor
  // part only.
  Association association = Association::kDescriptor;

  // The fields, once (core/fields.h); aliases are the names the CLI and
  // Python knew them by before (--intra, --window, --threshold, fallback=).
  template <class V>
  void Describe(V& v) {
    using fields::AtLeast, fields::In;
    v(intra_mode, {.name = "intra_mode",
                   .doc = "intra-image edges: Delaunay triangulation of segment centroids, or every pair (Intra-All)",
                   .alias = "intra"});
    v(inter_window, {.name = "inter_window", .range = AtLeast(1), .unit = "frames",
                     .doc = "inter-image edges join frames t and t+1..t+inter_window", .alias = "window"});
    v(inter_threshold, {.name = "inter_threshold", .range = In(-1, 1), .unit = "cosine",
                        .doc = "Eq. 1 similarity threshold theta (default per describer: classical 0.95, "
                               "dinov2/dino 0.80, clip 0.90)",
                        .alias = "threshold"});
    v(fallback_edge, {.name = "fallback_edge",
                      .doc = "when frames t and t+1 get no Eq. 1 edge, keep their single best pair",
                      .alias = "fallback"});
    v(close_loop, {.name = "close_loop", .doc = "also associate the last frames with the first (panoramas)",
                   .alias = "close_loop"});
    v(associate_all, {.name = "associate_all",
                      .doc = "no threshold: every segment gets an edge to its argmax in each frame (DA-All)",
                      .alias = "associate_all"});
    v(association, {.name = "association",
                    .doc = "inter-image edges: descriptor (Eq. 1), keypoints, either (the union) or both "
                           "(Eq. 1 edges the keypoints confirm); all but descriptor need keypoints.method",
                    .alias = "association"});
  }
  // The declared ranges (Describe); says which field broke which rule.
  bool IsValid(std::string* error) const;
};

// The names of EnumNames (fields::NameOf / ParseEnum).
const char* AssociationName(Association association);  // "descriptor", "keypoints", "either", "both"
// Parses those names; throws robohop::Error naming `option`.
Association ParseAssociation(const std::string& text, const std::string& option = "--association");

const char* IntraModeName(IntraMode mode);  // "delaunay", "complete"
// Parses "delaunay"/"intra-dt" or "complete"/"intra-all" (any case); throws
// robohop::Error naming `option`.
IntraMode ParseIntraMode(const std::string& text, const std::string& option = "graph.intra_mode");

}  // namespace robohop
