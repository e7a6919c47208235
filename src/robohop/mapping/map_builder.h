// Mapping (RoboHop Sec. III-A): an image sequence becomes a topological map.
// Each image is resized to the map's processing size, segmented, described;
// the segments become nodes; intra- and inter-image edges join them.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/fields.h"
#include "robohop/core/map.h"
#include "robohop/core/progress.h"
#include "robohop/description/describer.h"
#include "robohop/graph/graph_options.h"
#include "robohop/keypoints/keypoints.h"
#include "robohop/segmentation/segmenter.h"

namespace robohop {

// What to do with an image whose size differs from the map's first image.
enum class SizePolicy {
  kRefuse,  // throw robohop::Error naming the image and both sizes (default)
  kResize,  // resize it to the map's processing size anyway
};
inline constexpr std::array<fields::EnumName<SizePolicy>, 2> kSizePolicyNames{
    {{SizePolicy::kRefuse, "refuse"}, {SizePolicy::kResize, "resize"}}};
constexpr std::span<const fields::EnumName<SizePolicy>> EnumNames(SizePolicy) { return kSizePolicyNames; }

// Per-node CLIP vectors (TopologicalMap::clip) and the paper's stuff
// removal ("Querying the Map with Open Vocabulary": segments whose CLIP
// vector best matches a stuff label are dropped before object queries).
struct ClipMapOptions {
  std::string model_dir;        // a "clip" model folder; empty: no CLIP vectors
  Device device = Device::kCpu;  // the device the CLIP model runs on
  // "off": keep every segment; "remove": drop stuff segments before edges
  // are built; "flag": keep them (queries skip them, recomputing the flags
  // with the same labels). Needs model_dir unless "off".
  std::string stuff = "off";
  std::vector<std::string> stuff_labels{"floor", "ceiling", "wall"};
  std::vector<std::string> thing_labels{"object"};

  // The fields, once (core/fields.h); aliases are the names the CLI knew
  // them by before (--clip-model, --stuff-labels). `device` has none: the
  // front ends' --device sets the segmenter's, the describer's and CLIP's at
  // once; `stuff` none: the CLI's --remove-stuff / --flag-stuff set it.
  template <class V>
  void Describe(V& v) {
    v(model_dir, {.name = "model_dir", .doc = "CLIP model folder: store a CLIP vector per node (for query, plan "
                                              "--from-text); empty: none",
                  .alias = "clip_model"});
    v(device, {.name = "device", .doc = "the device the CLIP model runs on"});
    v(stuff, {.name = "stuff", .doc = "segments whose CLIP vector best matches a stuff label: kept (off), dropped "
                                      "before edges (remove) or kept but skipped by queries (flag); needs model_dir",
              .choices = "off|remove|flag"});
    v(stuff_labels, {.name = "stuff_labels", .doc = "stuff labels", .alias = "stuff_labels"});
    v(thing_labels, {.name = "thing_labels", .doc = "thing labels competing with them", .alias = "thing_labels"});
  }
  // The declared choices (Describe), then: stuff other than "off" needs
  // model_dir and valid labels (StuffOptions).
  bool IsValid(std::string* error) const;
};

struct MapBuildOptions {
  SegmenterOptions segmenter;
  DescriberOptions describer;
  GraphOptions graph;
  ClipMapOptions clip;
  // Images are resized (INTER_AREA, aspect kept) so that their width is this
  // many pixels before segmentation; 0 keeps the native size. [0, 8192].
  int processing_width = 320;
  SizePolicy size_policy = SizePolicy::kRefuse;
  // Automatic exposure before segmentation and description, for robustness
  // to illumination (issue 14): 0 leaves images as they are; otherwise each
  // image is scaled so that this percentile of its luminance becomes
  // exposure_level. 0 (off) or (0, 100]; off by default.
  double exposure_percentile = 0;
  double exposure_level = 200;  // (0, 255]
  // Local features per frame (method "none" by default: no keypoints), for
  // graph.association other than descriptor and for verifying matches.
  keypoints::KeypointOptions keypoints;
  // Photometric normalisation before segmentation and description (issue
  // 14; NormalizePhotometry with its defaults, after automatic exposure):
  // undoes exposure, colour cast and gamma changes for the whole pipeline,
  // segments included. Off by default. The describer "classical-illum"
  // normalises the descriptor's colour alone.
  bool normalize_photometry = false;
  // What the neural models (sam, fastsam, dinov2, dino, clip and the CLIP
  // vectors) resize to their input size (issue 31): "original", the frame
  // as it came (after the exposure and photometric normalization above), so
  // that a 960x540 frame is not first shrunk to the processing size and then
  // stretched back up to a 448x252 model input; or "processed", the image at
  // the processing size, as maps built before it did (their build options
  // have no "model_input": FromJson reads them as "processed", so their
  // queries are described as their frames were). Masks, the graph and the
  // classical describers use the processed image either way.
  std::string model_input = "original";
  // The name of the session a new map starts (Session::name, issue 26);
  // empty: the name of the folder holding the images ("day_left" for
  // day_left/0001.png). A map's later appends continue its last session.
  std::string session_name;
  // How the map file stores node descriptors and CLIP vectors (issue 28):
  // "float32" (4 bytes a value, the default) or "float16" (IEEE half, 2
  // bytes: a 384-d descriptor 768 instead of 1,536 bytes), read back and
  // computed in float32. Recorded in the build options, so a new file
  // written from the map (merge's output takes its first input's) stores
  // alike; an append or merge --into writes as the file's rows are stored.
  std::string descriptor_storage = "float32";

  // Every field, once (core/fields.h), flattened as "segmenter.sam.
  // points_per_side", "graph.inter_window", "processing_width", ...: the
  // JSON stored in maps, the CLI's flags and Python's keywords derive from
  // it. Aliases are the names the CLI and Python knew a field by before
  // ("width"); each is unique among the flattened names.
  template <class V>
  void Describe(V& v) {
    using fields::In, fields::OpenClosed;
    v.Group("segmenter", segmenter);
    v.Group("describer", describer);
    v.Group("graph", graph);
    v.Group("clip", clip);
    v.Group("keypoints", keypoints);
    v(processing_width, {.name = "processing_width", .range = In(0, 8192), .unit = "px",
                         .doc = "images are resized to this width before segmentation (0 = native size)",
                         .alias = "width"});
    v(size_policy, {.name = "size_policy",
                    .doc = "an image whose size differs from the map's first: refused, or resized anyway"});
    v(exposure_percentile, {.name = "exposure_percentile", .range = In(0, 100), .unit = "percent",
                            .doc = "automatic exposure: scale each image so that this percentile of its luminance "
                                   "becomes exposure_level (0 = off)"});
    v(exposure_level, {.name = "exposure_level", .range = OpenClosed(0, 255), .unit = "grey level",
                       .doc = "automatic exposure: the target luminance"});
    v(normalize_photometry, {.name = "normalize_photometry",
                             .doc = "normalise each image's exposure, white balance and gamma before segmentation "
                                    "and description"});
    v(model_input, {.name = "model_input",
                    .doc = "what the neural models resize to their input: the frame as it came (original) or the "
                           "image at the processing size (processed)",
                    .choices = "original|processed"});
    v(session_name, {.name = "session_name",
                     .doc = "the name of the session a new map starts (empty: the images' folder name, or the bag's file "
                            "stem with --bag); appends continue the map's last session"});
    v(descriptor_storage, {.name = "descriptor_storage",
                           .doc = "how the map file stores descriptors and CLIP vectors: float32 or float16 (half "
                                  "the bytes, computed in float32 after load)",
                           .choices = "float32|float16"});
  }
  // The declared ranges and choices of every field (named by their
  // flattened names, "segmenter.min_area_fraction must be in [0, 1), got
  // 2"), then each struct's cross-field rules (named alike) and the
  // association's need of keypoints. The segmenter
  // SegmenterMethod::kCallerMasks and the describer
  // DescriberMethod::kCallerDescriptors (read back from maps) are accepted.
  bool IsValid(std::string* error) const;
  // The options as JSON (fields::ToJson of Describe), stored in the map
  // file (build_options_json).
  std::string ToJson() const;
  // Inverse of ToJson, for a map's stored options: missing keys keep their
  // defaults, but a missing "model_input" is "processed" (maps built before
  // it); the layout maps stored before the declaration ("exposure":
  // {"percentile", "level"}, "photometry": {"normalize"}) is read too; keys
  // it does not know (a map written by a newer version) are ignored. Throws
  // robohop::Error on malformed JSON or a value of the wrong kind.
  static MapBuildOptions FromJson(const std::string& json);
};

// The options `map` was built with (its build_options_json, FromJson); a
// map that records none (built in memory) has the defaults. Throws
// robohop::Error naming the map's build options when they are malformed.
// (The map keeps them as JSON text: core/ cannot hold mapping's type.)
MapBuildOptions BuildOptionsOf(const TopologicalMap& map);
// The options session `session` of `map` was built with (its record's
// build_options_json; the map's, BuildOptionsOf, when it has no record or
// the record none). Appends continue the last session with its own.
MapBuildOptions BuildOptionsOf(const TopologicalMap& map, std::uint32_t session);

// The record of the session a new map starts (issue 26): a fresh id
// (NewSessionId), created now (UTC, ISO 8601 "2026-12-22T06:30:00Z"),
// `source` (where its images came from), options.session_name or else
// `default_name`, options.ToJson(), the descriptor name and dimension.
Session NewMapSession(const MapBuildOptions& options, const std::string& source, const std::string& default_name,
                      const std::string& descriptor_name, std::int64_t descriptor_dim);

// The record of the session a new map of image files starts (BuildMap; a
// sharded build's shards, mapping/shards.h): NewMapSession with `source`
// the images' folder (their distinct folders joined by "; ", in first-seen
// order, when they come from several) and default name the first image's
// folder name.
Session NewImageFilesSession(const MapBuildOptions& options, const std::vector<std::string>& image_paths,
                             const std::string& descriptor_name, std::int64_t descriptor_dim);

// The result of processing one image: its frame, segments and descriptors.
struct FrameObservation {
  Frame frame;
  cv::Mat image;                  // BGR at processing size
  std::vector<Segment> segments;  // masks at processing size
  Matrix descriptors;             // segments.size() x D, rows l2-normalized
  std::optional<Matrix> clip;     // segments.size() x C when CLIP is on
  std::optional<FrameKeypoints> keypoints;  // when MapBuildOptions::keypoints is on
};

// A frame prepared for segmentation and description (FrameProcessor::
// PrepareImage): `image` at the processing size, with the exposure and
// photometric normalization the options ask for (segments, the graph and
// the classical describers are at its size); `source`, the frame as it came
// with the same normalization, for the neural models to resize straight to
// their own input (MapBuildOptions::model_input "original"; empty when no
// model runs, when the options say "processed", or when the frame already
// is at the processing size: the models then resize `image`).
struct PreparedImage {
  cv::Mat image;
  cv::Mat source;
};

// The methods a map's build options record for frames whose masks or
// descriptors the caller gave (robohop.MapBuilder.add_frame(masks=...,
// descriptors=...)), SegmenterMethod::kCallerMasks ("caller-masks") and
// DescriberMethod::kCallerDescriptors ("caller-descriptors"), came from no
// segmenter or describer robohop can run. MapBuildOptions::IsValid accepts
// them (they are read back from maps); a FrameProcessor with them segments
// or describes nothing: ProcessImage (the segmenter) and Complete without
// descriptors (the describer) throw robohop::Error saying to give the
// query's own masks and descriptors, and BuildMap (files) and
// BuildMapFromImages refuse them.

// Refuses (robohop::Error opening with `refusal`, e.g. "cannot map image
// files with ") the caller's methods above, before any work: frames of image
// files are segmented and described by robohop.
void RequireRunnableMethods(const MapBuildOptions& options, const std::string& refusal);

// Default Eq. 1 inter-image threshold and localization match threshold for a
// describer method: the classical values are tuned (GraphOptions,
// LocalizerOptions); neural descriptors spread wider on the unit sphere, so
// they get lower ones (dinov2/dino 0.80 / 0.85, clip 0.90 / 0.92).
float DefaultInterThreshold(DescriberMethod describer_method);
float DefaultMatchThreshold(DescriberMethod describer_method);

// Segments and describes single images (one per call), adds CLIP vectors and
// drops stuff segments when the options ask for it. Segmenters and
// describers come from robohop::models (built in or libtorch). Not
// thread-safe; make one per thread.
class FrameProcessor {
 public:
  explicit FrameProcessor(const MapBuildOptions& options);
  ~FrameProcessor();

  // Reads, resizes and processes `path`. `map_size` is the map's processing
  // size (empty: derived from this image and the options). Under
  // SizePolicy::kRefuse an image whose own processing size differs from it
  // (another aspect ratio, or another size at processing_width 0) is refused.
  // Throws robohop::Error naming the file for unreadable images, size
  // mismatch, or an image with no segments.
  FrameObservation Process(const std::string& path, cv::Size map_size = {});
  // Processes an image already in memory (e.g. rendered).
  FrameObservation ProcessImage(const cv::Mat& image_bgr, const std::string& path,
                                cv::Size processing_size = {});
  // ProcessImage's steps one by one, for segments that come from elsewhere
  // (your own SAM masks, e.g. from Python). PrepareImage: the image at the
  // processing size (empty: derived from the image and the options), with
  // the exposure and photometric normalization the options ask for, and the
  // frame as it came for the neural models (PreparedImage).
  PreparedImage PrepareImage(const cv::Mat& image_bgr, const std::string& path,
                             cv::Size processing_size = {}) const;
  // Complete: the rest for `segments` of `prepared.image` (masks at its
  // size): `descriptors` (one row per segment, rows normalized) or else the
  // describer's; CLIP vectors and stuff removal, and keypoints, when the
  // options ask for them. Throws robohop::Error naming `path` when the
  // descriptors do not match the segments.
  FrameObservation Complete(PreparedImage prepared, std::vector<Segment> segments,
                            std::optional<Matrix> descriptors, const std::string& path);

  std::string DescriptorName() const;

 private:
  void RemoveStuff(FrameObservation& obs) const;

  MapBuildOptions options_;
  std::unique_ptr<Segmenter> segmenter_;
  std::unique_ptr<Describer> describer_;
  std::unique_ptr<Describer> clip_;  // CLIP image vectors, when on
  Matrix stuff_labels_;              // stuff labels then thing labels, when removing
  bool models_see_source_ = false;   // PreparedImage::source is kept for a model
};

// The processing size for a source image of `source` size (saturated at
// INT_MAX, so that RequireProcessableSize can refuse it).
cv::Size ProcessingSize(cv::Size source, int processing_width);

// The frame limits on processed images: both sides within
// InputLimits::max_mask_side and the area within max_mask_pixels (a map
// frame and its masks must fit them to be stored and read back). Throws
// robohop::Error naming `what` (the file, or "image" for an array) and both
// sizes when an image of `source` size processed at `processed` size breaks
// them (e.g. a 1x200 image is 320x64000 at processing width 320). Checked by
// PrepareImage (so by every front end) before anything of that size is
// allocated.
void RequireProcessableSize(cv::Size source, cv::Size processed, const std::string& what);

// The one rule for an image joining (or localized against) a map: under
// SizePolicy::kRefuse, an image of `source` size must have the map's
// processing size `map_size` at options.processing_width (so the same
// aspect ratio, and at width 0 the same size); else throws robohop::Error
// naming `what`, both sizes and `remedy`. A no-op when `map_size` is empty.
// FrameProcessor::Process checks it (CLI map, localize); so does the
// viewer's /api/localize.
void RequireMapSize(const MapBuildOptions& options, cv::Size source, cv::Size map_size, const std::string& what,
                    const std::string& remedy = "pass --resize to force it");

// The worker threads of image processing (ProcessImageFiles' `threads`),
// declared once: the CLI's --threads of map, localize, eval localization
// and eval association.
struct WorkerOptions {
  int threads = 0;
  template <class V>
  void Describe(V& v) {
    v(threads, {.name = "threads", .range = fields::In(0, 256), .doc = "worker threads for image processing (0: all cores)"});
  }
  bool IsValid(std::string* error) const { return fields::CheckRanges(*this, error); }
};

// Processes image files on `threads` worker threads (0: hardware threads),
// each with its own FrameProcessor, keeping the input order; drops the
// images from the observations unless `keep_images`. `map_size` as in
// FrameProcessor::Process; when empty, the first image fixes it. The first
// error (in input order) is rethrown.
std::vector<FrameObservation> ProcessImageFiles(const std::vector<std::string>& paths,
                                                const MapBuildOptions& options,
                                                cv::Size map_size = {},
                                                const ProgressCallback& progress = {},
                                                int threads = 0, bool keep_images = false);

// Appends observations as frames and nodes to `map` (no edges), in its last
// session (NumSessions() - 1).
void AppendObservations(TopologicalMap& map, std::vector<FrameObservation> observations);

// Builds a map from image files, or extends `existing` (new frames appended
// after its last frame, in its last session; old frames and edges are kept
// as they are and only edges touching new frames are computed). A new map
// (or an `existing` without frames and session records) gets one session,
// NewMapSession: its source the images' folder (their distinct folders
// joined by "; " when they come from several), its default name that
// folder's name. Reports progress per image; a callback returning false
// cancels with robohop::Error("cancelled").
TopologicalMap BuildMap(const std::vector<std::string>& image_paths,
                        const MapBuildOptions& options, const ProgressCallback& progress = {},
                        const TopologicalMap* existing = nullptr);

// Builds a map from images in memory (used by `robohop demo` and tests),
// one session (NewMapSession) whose source is `source` (e.g. a bag and
// topic) and default name "".
TopologicalMap BuildMapFromImages(const std::vector<cv::Mat>& images,
                                  const MapBuildOptions& options, const std::string& source = "");

// A map (frames, nodes, descriptors; no edges) holding copies of the
// observations' geometry and descriptors (not their images).
TopologicalMap MapOfObservations(const std::vector<FrameObservation>& observations);

// Adds intra and inter edges for frames >= first_new_frame (`keypoints`
// matches the map's keypoints when options.association needs them).
void BuildEdges(TopologicalMap& map, const GraphOptions& options, FrameId first_new_frame,
                const keypoints::KeypointOptions& keypoints = {});

}  // namespace robohop
