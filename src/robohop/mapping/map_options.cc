// MapBuildOptions / ClipMapOptions: validation and the JSON stored in maps,
// both derived from the fields' declarations (Describe, core/fields.h).
#include <nlohmann/json.hpp>

#include "robohop/core/error.h"
#include "robohop/core/options_json.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/queries/stuff.h"

namespace robohop {

bool ClipMapOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!fields::CheckRanges(*this, error)) return false;  // the declared choices (Describe)
  if (stuff != "off" && model_dir.empty()) return fail("model_dir must be set for stuff \"" + stuff + "\"");
  StuffOptions so;
  so.labels = stuff_labels;
  so.thing_labels = thing_labels;
  std::string sub;
  if (stuff != "off" && !so.IsValid(&sub)) return fail("stuff_labels / thing_labels: " + sub);
  return true;
}

bool MapBuildOptions::IsValid(std::string* error) const {
  // The caller's masks / descriptors (SegmenterMethod::kCallerMasks,
  // DescriberMethod::kCallerDescriptors) are no choice of the segmentation /
  // description modules; their other fields are checked as the default
  // method's.
  MapBuildOptions o = *this;
  if (o.segmenter.method == SegmenterMethod::kCallerMasks) o.segmenter.method = SegmenterOptions{}.method;
  if (o.describer.method == DescriberMethod::kCallerDescriptors) o.describer.method = DescriberOptions{}.method;
  // Every declared range and choice, named as the tree flattens them.
  if (!fields::CheckRanges(o, error)) return false;
  // Then each part's cross-field rules, their fields named alike.
  std::string sub;
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!o.segmenter.IsValid(&sub)) return fail("segmenter." + sub);
  if (!o.describer.IsValid(&sub)) return fail("describer." + sub);
  if (!o.graph.IsValid(&sub)) return fail("graph." + sub);
  if (!o.clip.IsValid(&sub)) return fail("clip." + sub);
  if (!o.keypoints.IsValid(&sub)) return fail("keypoints." + sub);
  if (graph.association != Association::kDescriptor && !keypoints.enabled()) {
    std::string methods;  // the declared keypoint methods but none
    for (const auto& n : keypoints::kKeypointMethodNames)
      if (n.value != keypoints::KeypointMethod::kNone) methods += (methods.empty() ? "" : "|") + std::string(n.name);
    return fail(std::string("graph.association '") + AssociationName(graph.association) + "' needs keypoints.method " +
                fields::ChoicesText(methods.c_str()));
  }
  return true;
}

float DefaultInterThreshold(DescriberMethod method) {
  if (method == DescriberMethod::kDinov2 || method == DescriberMethod::kDino) return 0.80f;
  if (method == DescriberMethod::kClip) return 0.90f;
  return GraphOptions{}.inter_threshold;
}

float DefaultMatchThreshold(DescriberMethod method) {
  if (method == DescriberMethod::kDinov2 || method == DescriberMethod::kDino) return 0.85f;
  if (method == DescriberMethod::kClip) return 0.92f;
  return 0.97f;  // LocalizerOptions::match_threshold, tuned for classical-v1
}

std::string MapBuildOptions::ToJson() const { return fields::ToJson(*this).dump(); }

namespace {

// Maps written before the options were declared (Describe) stored a few
// fields under other keys: "exposure": {"percentile", "level"} and
// "photometry": {"normalize"}. Moved to the declared keys (a declared key
// given too wins).
void TranslateLegacyLayout(nlohmann::json& j) {
  auto move = [&](const char* group, const char* key, const char* field) {
    const auto g = j.find(group);
    if (g == j.end() || !g->is_object()) return;
    const auto v = g->find(key);
    if (v != g->end() && !j.contains(field)) j[field] = *v;
  };
  move("exposure", "percentile", "exposure_percentile");
  move("exposure", "level", "exposure_level");
  move("photometry", "normalize", "normalize_photometry");
  j.erase("exposure");
  j.erase("photometry");
}

}  // namespace

namespace {

MapBuildOptions ParseBuildOptions(const std::string& text, const std::string& what) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(what + " are not valid JSON: " + e.what());
  }
  Require(j.is_object(), what + ": a JSON object is expected");
  TranslateLegacyLayout(j);
  MapBuildOptions o;
  // Maps built before issue 31 have no "model_input": their models saw the
  // processed image.
  o.model_input = "processed";
  // A map's own record: keys a newer version wrote are ignored.
  fields::FromJson(j, o, what, fields::UnknownKeys::kIgnore);
  return o;
}

}  // namespace

MapBuildOptions MapBuildOptions::FromJson(const std::string& text) {
  return ParseBuildOptions(text, "map build options");
}

MapBuildOptions BuildOptionsOf(const TopologicalMap& map) {
  if (map.build_options_json.empty()) return MapBuildOptions{};
  return ParseBuildOptions(map.build_options_json, "the map's recorded build options (build_options_json)");
}

MapBuildOptions BuildOptionsOf(const TopologicalMap& map, std::uint32_t session) {
  if (session >= map.sessions.size() || map.sessions[session].build_options_json.empty()) return BuildOptionsOf(map);
  return ParseBuildOptions(map.sessions[session].build_options_json,
                           "the recorded build options of session " + std::to_string(session) + " ('" +
                               map.sessions[session].name + "')");
}

}  // namespace robohop
