// Segment-level localization evaluation (RoboHop Sec. IV-A.2, GPCampus):
// a map sequence and a query sequence of the same route; a query segment is
// correct when its best map node lies within `radius` frames of the query's
// own index; image-level Recall@1 votes the localized frame.
#pragma once

#include <vector>

#include "robohop/mapping/map_builder.h"

namespace robohop {

struct LocalizationEvalOptions {
  MapBuildOptions build;           // the same for map and query
  int radius = 5;                  // frames, >= 0
  std::vector<int> layers{0, 1, 2};  // each in [0, 8], at least one
  // Inter-image edge settings to evaluate: false = intra edges only (each
  // query image alone), true = map inter edges and query-sequence inter edges.
  std::vector<bool> inter{false, true};

  bool IsValid(std::string* error) const;
};

struct LocalizationEvalRow {
  int layers = 0;
  bool inter = false;
  double segment_recall_at_1 = 0;  // fraction of query segments correct
  double image_recall_at_1 = 0;    // fraction of query images correct
  std::size_t query_segments = 0;
  std::size_t query_images = 0;
};

// Evaluates already processed sequences (observations at the same size).
std::vector<LocalizationEvalRow> EvaluateLocalization(const std::vector<FrameObservation>& map_frames,
                                                      const std::vector<FrameObservation>& queries,
                                                      const LocalizationEvalOptions& options);

}  // namespace robohop
