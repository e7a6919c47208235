// Segment-level association accuracy (RoboHop Sec. IV-A.1, Table I "object
// instance / category recognition"): images with ground-truth instance
// masks; each segment is assigned to the ground-truth instance it overlaps
// best (IoU >= min_iou), segments under min_area_fraction of the image are
// dropped, and every assigned segment is matched by nearest-neighbour
// descriptor (largest dot product of the l2-normalized descriptors) among
// the assigned segments of all OTHER images. Top-1 instance accuracy: the
// match belongs to the same instance; category accuracy: to an instance of
// the same category.
//
// Data set folder (what `robohop eval association DIR` reads):
//   DIR/images/<stem>.png|jpg|...   the images (any ListImages extension),
//                                   in name order; sizes may differ
//   DIR/instances/<stem>.png        one per image, same size as the image:
//                                   a single-channel 8- or 16-bit PNG, each
//                                   pixel the integer id of the instance it
//                                   shows, 0 = background / unlabelled
//                                   (never a match target); an instance
//                                   keeps its id in every image showing it
//   DIR/categories.json             {"<instance id>": "<category>", ...},
//                                   naming every id > 0 used in the masks
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/fields.h"
#include "robohop/core/progress.h"
#include "robohop/description/describer.h"
#include "robohop/mapping/map_builder.h"

namespace robohop {

struct AssociationEvalOptions {
  // Segmenter, describer and processing size (images are processed as for a
  // map; ground-truth masks are resized to the processing size, nearest).
  MapBuildOptions build;
  // Further descriptors evaluated on the same segments (e.g. npy folders of
  // CLIP and DINO features for SAM masks), each reported as its own row.
  std::vector<DescriberOptions> extra_describers;
  // A segment is assigned to its best ground-truth instance when their IoU
  // is at least this. [0, 1].
  double min_iou = 0.2;
  // Segments under this fraction of the image area are not evaluated (the
  // paper's 0.2%). [0, 1).
  double min_area_fraction = 0.002;

  // The scalar fields, once (core/fields.h); the CLI's --min-iou and
  // --min-segment-area (the alias) derive from it. `build` is declared by
  // MapBuildOptions and derived on its own (the CLI's AddBuildFlags), and
  // extra_describers (a list of structs; the CLI's --compare-npy) is checked
  // by IsValid, so neither is listed here.
  template <class V>
  void Describe(V& v) {
    v(min_iou, {.name = "min_iou", .range = fields::In(0, 1), .unit = "IoU",
                .doc = "assign a segment to its best ground-truth instance at this IoU"});
    v(min_area_fraction, {.name = "min_area_fraction", .range = {.lo = 0, .hi = 1, .hi_open = true},
                          .unit = "of the image area", .doc = "do not evaluate segments under this fraction of the image",
                          .alias = "min_segment_area"});
  }
  // build's and each extra describer's checks, then the declared ranges.
  bool IsValid(std::string* error) const;
};

// One evaluated segment of one descriptor type.
struct AssociationMatch {
  std::uint32_t image = 0;         // index into the image list
  std::uint32_t segment = 0;       // index of the segment in its image
  int instance = 0;                // assigned ground-truth instance id
  double iou = 0;                  // with that instance
  std::uint32_t match_image = 0;   // nearest neighbour in another image
  std::uint32_t match_segment = 0;
  int match_instance = 0;
  float similarity = 0.f;
  bool instance_correct = false;
  bool category_correct = false;
};

struct AssociationDescriptorResult {
  std::string descriptor;          // describer name (npy: "npy:<folder name>")
  double instance_accuracy = 0;    // fraction of evaluated segments
  double category_accuracy = 0;
  std::vector<AssociationMatch> matches;  // one per evaluated segment
};

struct AssociationEvalResult {
  std::size_t images = 0;
  std::size_t segments_total = 0;       // all segments of all images
  std::size_t segments_small = 0;       // dropped: under min_area_fraction
  std::size_t segments_unassigned = 0;  // best IoU under min_iou (or background)
  std::size_t segments = 0;             // evaluated (assigned, large enough, and
                                        // another image has an assigned segment)
  std::size_t instances = 0;            // distinct instances among evaluated segments
  std::size_t categories = 0;           // distinct categories among them
  // Evaluated segments whose instance has an assigned segment in another
  // image (the ones an instance match is possible for).
  std::size_t segments_matchable = 0;
  std::vector<AssociationDescriptorResult> descriptors;  // build.describer first
  // The inter-image edges a map of the images (in order) would get with
  // build.graph (its association: descriptor, keypoints, either, both) and
  // build.keypoints, judged where both ends are evaluated segments.
  struct Edges {
    std::size_t total = 0;    // inter-image edges
    std::size_t judged = 0;   // both ends evaluated (assigned, large enough)
    std::size_t correct = 0;  // ... and of one instance
    double precision = 0;     // correct / judged
    double correct_per_segment = 0;  // correct / evaluated segments
  } edges;
};

// Ground truth of one image: CV_32S instance ids at the image's size.
// Reads an 8- or 16-bit single-channel PNG; throws robohop::Error naming the
// file when it is missing, not single-channel or of another depth.
cv::Mat ReadInstanceMask(const std::string& path);
// {"<id>": "<category>"}; throws robohop::Error naming the file when it is
// missing or malformed, or an id is not a positive integer.
std::map<int, std::string> ReadCategories(const std::string& path);

// Descriptors of one type for every image: per_image[i] has one row per
// segment of image i (l2-normalized rows).
struct AssociationDescriptorSet {
  std::string name;
  std::vector<Matrix> per_image;
};

// The name a describer's results are reported under: its Name(), or for
// npy "npy:<folder name>" (several npy folders can be compared).
std::string AssociationDescriptorName(const DescriberOptions& options);

// Evaluates processed images (their segments; their `descriptors` are not
// used). `instances[i]` is the CV_32S ground truth of observations[i],
// resized to its frame size with nearest neighbour when it differs. Each
// descriptor set gives one AssociationDescriptorResult, in order. Among
// equally similar neighbours the first in (image, segment) order wins. Throws
// robohop::Error on fewer than two images, count or row mismatches, an
// instance id without a category, or invalid options. O(S^2 D) for S
// evaluated segments.
AssociationEvalResult EvaluateAssociation(const std::vector<FrameObservation>& observations,
                                          const std::vector<cv::Mat>& instances,
                                          const std::map<int, std::string>& categories,
                                          const std::vector<AssociationDescriptorSet>& descriptors,
                                          const AssociationEvalOptions& options);

// Reads the data set folder (layout above), processes its images on
// `threads` threads (0: hardware threads) and evaluates. Throws
// robohop::Error naming the file or folder at fault (a missing instance
// mask, a mask of another size than its image, ...).
AssociationEvalResult EvaluateAssociationDataset(const std::string& dir,
                                                 const AssociationEvalOptions& options,
                                                 const ProgressCallback& progress = {},
                                                 int threads = 0);

}  // namespace robohop
