// What a navigation controller sees in one frame: the segments of
// the current image, their level-0 descriptors (rows l2-normalized) and,
// optionally, the descriptors aggregated over the image's own intra-image
// graph (Eq. 2, as the map's nodes were), which controllers prefer when
// present. Built from a FrameProcessor result (segment + describe) or by
// hand (tests, ground-truth segments).
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/map.h"
#include "robohop/core/matrix.h"
#include "robohop/core/types.h"
#include "robohop/graph/graph_options.h"
#include "robohop/localization/alignment.h"
#include "robohop/mapping/map_builder.h"

namespace robohop::navigation {

struct Observation {
  std::vector<Segment> segments;
  Matrix descriptors;                // segments.size() x D, h^0, rows normalized
  std::optional<Matrix> aggregated;  // segments.size() x D, normalized, or none
  cv::Size image_size;               // pixels (segments' coordinates)

  // The rows controllers match: aggregated when present, else descriptors.
  const Matrix& MatchRows() const { return aggregated ? *aggregated : descriptors; }
};

// Takes the processed frame's segments and descriptors (moved) and, when
// layers > 0, aggregates them over the frame's intra-image edges
// (`graph.intra_mode`) through the localization module's query path.
Observation MakeObservation(FrameObservation frame, const GraphOptions& graph, int layers);

// Horizontal offset of a segment's centroid from the image centre, in units
// of half the image width: -1 at the left edge, +1 at the right edge.
double NormalizedOffset(const Segment& segment, cv::Size image_size);
// The same for a map node's centroid in its own frame (localization/alignment.h).
using robohop::NormalizedOffset;
// Segment area as a fraction of the image area.
double AreaFraction(const Segment& segment, cv::Size image_size);

}  // namespace robohop::navigation
