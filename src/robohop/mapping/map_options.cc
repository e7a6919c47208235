// MapBuildOptions / ClipMapOptions: validation and the JSON stored in maps.
#include <nlohmann/json.hpp>

#include "robohop/core/error.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/queries/stuff.h"

namespace robohop {

// Field-by-field JSON of the model option structs (missing keys keep their
// defaults), stored with every map.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SamOptions, points_per_side, points_per_batch, pred_iou_thresh,
                                                stability_score_thresh, stability_score_offset, mask_threshold,
                                                box_nms_thresh, crop_n_layers, crop_nms_thresh, crop_overlap_ratio,
                                                crop_n_points_downscale_factor, min_mask_region_area)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(FastSamOptions, confidence, iou, image_size, max_detections)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ClipMapOptions, model_dir, device, stuff, stuff_labels,
                                                thing_labels)
}  // namespace robohop
namespace robohop::keypoints {
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(KeypointOptions, method, max_keypoints, ratio, mutual, model,
                                                ransac_px, ransac_confidence, min_inliers, min_shared, min_score)
}  // namespace robohop::keypoints
namespace robohop {

bool ClipMapOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (stuff != "off" && stuff != "remove" && stuff != "flag")
    return fail("ClipMapOptions.stuff must be \"off\", \"remove\" or \"flag\", got \"" + stuff + "\"");
  if (stuff != "off" && model_dir.empty())
    return fail("ClipMapOptions.model_dir must be set for stuff removal");
  if (!model_dir.empty() && device != "cpu" && device != "cuda")
    return fail("ClipMapOptions.device must be \"cpu\" or \"cuda\", got \"" + device + "\"");
  StuffOptions so;
  so.labels = stuff_labels;
  so.thing_labels = thing_labels;
  std::string sub;
  if (stuff != "off" && !so.IsValid(&sub)) return fail("ClipMapOptions: " + sub);
  return true;
}

bool MapBuildOptions::IsValid(std::string* error) const {
  std::string sub;
  // The caller's masks / descriptors (kCallerMasks, kCallerDescriptors) are
  // no method of the segmentation / description modules; their other fields
  // are checked as the default method's.
  SegmenterOptions s = segmenter;
  if (s.method == kCallerMasks) s.method = SegmenterOptions{}.method;
  DescriberOptions d = describer;
  if (d.method == kCallerDescriptors) d.method = DescriberOptions{}.method;
  if (!s.IsValid(&sub)) { if (error) *error = sub; return false; }
  if (!d.IsValid(&sub)) { if (error) *error = sub; return false; }
  if (!graph.IsValid(&sub)) { if (error) *error = sub; return false; }
  if (!clip.IsValid(&sub)) { if (error) *error = sub; return false; }
  if (!keypoints.IsValid(&sub)) { if (error) *error = sub; return false; }
  if (graph.association != Association::kDescriptor && !keypoints.enabled()) {
    if (error)
      *error = std::string("GraphOptions.association '") + AssociationName(graph.association) +
               "' needs KeypointOptions.method sift, rootsift or orb";
    return false;
  }
  if (processing_width < 0 || processing_width > 8192) {
    if (error) *error = "processing_width must be in [0, 8192], got " + std::to_string(processing_width);
    return false;
  }
  if (!(exposure_percentile >= 0 && exposure_percentile <= 100)) {
    if (error) *error = "exposure_percentile must be 0 (off) or in (0, 100], got " + std::to_string(exposure_percentile);
    return false;
  }
  if (model_input != "original" && model_input != "processed") {
    if (error) *error = "model_input must be \"original\" or \"processed\", got \"" + model_input + "\"";
    return false;
  }
  if (!(exposure_level > 0 && exposure_level <= 255)) {
    if (error) *error = "exposure_level must be in (0, 255], got " + std::to_string(exposure_level);
    return false;
  }
  return true;
}

float DefaultInterThreshold(const std::string& method) {
  if (method == "dinov2" || method == "dino") return 0.80f;
  if (method == "clip") return 0.90f;
  return GraphOptions{}.inter_threshold;
}

float DefaultMatchThreshold(const std::string& method) {
  if (method == "dinov2" || method == "dino") return 0.85f;
  if (method == "clip") return 0.92f;
  return 0.97f;  // LocalizerOptions::match_threshold, tuned for classical-v1
}

std::string MapBuildOptions::ToJson() const {
  nlohmann::json j;
  j["segmenter"] = {{"method", segmenter.method},
                    {"min_area_fraction", segmenter.min_area_fraction},
                    {"felzenszwalb_k", segmenter.felzenszwalb_k},
                    {"felzenszwalb_sigma", segmenter.felzenszwalb_sigma},
                    {"felzenszwalb_min_size", segmenter.felzenszwalb_min_size},
                    {"masks_dir", segmenter.masks_dir},
                    {"model_dir", segmenter.model_dir},
                    {"device", segmenter.device},
                    {"sam", segmenter.sam},
                    {"fastsam", segmenter.fastsam}};
  j["describer"] = {{"method", describer.method},
                    {"descriptors_dir", describer.descriptors_dir},
                    {"model_dir", describer.model_dir},
                    {"device", describer.device}};
  j["graph"] = {{"intra_mode", IntraModeName(graph.intra_mode)},
                {"inter_window", graph.inter_window},
                {"inter_threshold", graph.inter_threshold},
                {"fallback_edge", graph.fallback_edge},
                {"close_loop", graph.close_loop},
                {"associate_all", graph.associate_all},
                {"association", AssociationName(graph.association)}};
  j["clip"] = clip;
  j["processing_width"] = processing_width;
  j["size_policy"] = size_policy == SizePolicy::kRefuse ? "refuse" : "resize";
  j["exposure"] = {{"percentile", exposure_percentile}, {"level", exposure_level}};
  j["keypoints"] = keypoints;
  j["photometry"] = {{"normalize", normalize_photometry}};
  j["model_input"] = model_input;
  return j.dump();
}

namespace {
template <typename T>
void Read(const nlohmann::json& j, const char* key, T& field) {
  if (j.contains(key)) field = j.at(key).get<T>();
}
}  // namespace

MapBuildOptions MapBuildOptions::FromJson(const std::string& text) {
  MapBuildOptions o;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("map build options are not valid JSON: ") + e.what());
  }
  try {
    if (j.contains("segmenter")) {
      const auto& s = j["segmenter"];
      SegmenterOptions& g = o.segmenter;
      Read(s, "method", g.method);
      Read(s, "min_area_fraction", g.min_area_fraction);
      Read(s, "felzenszwalb_k", g.felzenszwalb_k);
      Read(s, "felzenszwalb_sigma", g.felzenszwalb_sigma);
      Read(s, "felzenszwalb_min_size", g.felzenszwalb_min_size);
      Read(s, "masks_dir", g.masks_dir);
      Read(s, "model_dir", g.model_dir);
      Read(s, "device", g.device);
      Read(s, "sam", g.sam);
      Read(s, "fastsam", g.fastsam);
    }
    if (j.contains("describer")) {
      const auto& d = j["describer"];
      Read(d, "method", o.describer.method);
      Read(d, "descriptors_dir", o.describer.descriptors_dir);
      Read(d, "model_dir", o.describer.model_dir);
      Read(d, "device", o.describer.device);
    }
    if (j.contains("graph")) {
      const auto& g = j["graph"];
      o.graph.intra_mode = ParseIntraMode(g.value("intra_mode", std::string("delaunay")));
      Read(g, "inter_window", o.graph.inter_window);
      Read(g, "inter_threshold", o.graph.inter_threshold);
      Read(g, "fallback_edge", o.graph.fallback_edge);
      Read(g, "close_loop", o.graph.close_loop);
      Read(g, "associate_all", o.graph.associate_all);
      o.graph.association = ParseAssociation(g.value("association", std::string("descriptor")), "graph.association");
    }
    Read(j, "clip", o.clip);
    Read(j, "keypoints", o.keypoints);
    Read(j, "processing_width", o.processing_width);
    o.size_policy = j.value("size_policy", std::string("refuse")) == "resize" ? SizePolicy::kResize
                                                                            : SizePolicy::kRefuse;
    if (j.contains("exposure")) {  // maps written before it have none: off
      Read(j["exposure"], "percentile", o.exposure_percentile);
      Read(j["exposure"], "level", o.exposure_level);
    }
    if (j.contains("photometry")) Read(j["photometry"], "normalize", o.normalize_photometry);
    // Maps built before issue 31 have none: their models saw the processed image.
    o.model_input = "processed";
    Read(j, "model_input", o.model_input);
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("map build options have a wrong field: ") + e.what());
  }
  return o;
}

}  // namespace robohop
