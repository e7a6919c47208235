// Options for building the map's edges (RoboHop Sec. III-A, "Edges").
#pragma once

#include <string>

namespace robohop {

enum class IntraMode {
  kDelaunay,  // Delaunay triangulation of segment centroids (paper default)
  kComplete,  // every pair of segments in an image ("Intra-All")
};

// How inter-image edges are found between two frames of the window.
enum class Association {
  kDescriptor,  // Eq. 1 on the node descriptors (the paper)
  kKeypoints,   // segments sharing verified keypoint matches (keypoints/keypoints.h)
  kEither,      // an edge when either finds it (the union)
  kBoth,        // an Eq. 1 edge only when its two segments are keypoint-linked too
};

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

  bool IsValid(std::string* error) const;
};

const char* AssociationName(Association association);  // "descriptor", "keypoints", "either", "both"
// Parses those names; throws robohop::Error naming `option`.
Association ParseAssociation(const std::string& text, const std::string& option = "--association");

const char* IntraModeName(IntraMode mode);
// Parses "delaunay"/"intra-dt" or "complete"/"intra-all"; throws robohop::Error.
IntraMode ParseIntraMode(const std::string& text);

}  // namespace robohop
