// MapBuildOptions declared once (issue 25): every field reachable by name,
// unique aliases, the JSON derived from the declaration, and the layout
// maps stored before it still read.
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "robohop/core/error.h"
#include "robohop/core/fields.h"
#include "robohop/core/options_json.h"
#include "robohop/mapping/map_builder.h"

namespace robohop {
namespace {

// Every field by its flattened name, as text.
std::map<std::string, std::string> Values(const MapBuildOptions& options) {
  std::map<std::string, std::string> out;
  MapBuildOptions copy = options;
  fields::ForEachField(copy, [&](const std::string& name, auto& member, const fields::Spec&) {
    out[name] = fields::ValueText(member);
  });
  return out;
}

void ExpectSameFields(const MapBuildOptions& a, const MapBuildOptions& b) {
  const auto va = Values(a), vb = Values(b);
  ASSERT_EQ(va.size(), vb.size());
  for (const auto& [name, value] : va) EXPECT_EQ(vb.at(name), value) << name;
}

// A value of the field other than `v`, within its declared range or
// choices (image sizes stay multiples of 32: twice the default first).
template <class T>
T OtherValue(const T& v, const std::string& name, const fields::Spec& spec) {
  if constexpr (fields::kIsText<T>) {
    if (!*spec.choices) return "/other/" + name;
    for (const std::string& c : fields::SplitChoices(spec.choices))
      if (c != v) return c;
    return v;
  } else if constexpr (fields::kIsTextList<T>) {
    return {name + "_a", name + "_b"};
  } else if constexpr (std::is_same_v<T, bool>) {
    return !v;
  } else if constexpr (std::is_enum_v<T>) {
    for (const auto& n : EnumNames(T{}))
      if (n.value != v) return n.value;
    return v;
  } else {
    const double d = static_cast<double>(v);
    for (double x : {d * 2, d / 2, d + 1, d - 1}) {
      if (x == d || !spec.range.Contains(x)) continue;
      if (std::is_integral_v<T> && x != static_cast<double>(static_cast<long long>(x))) continue;
      return static_cast<T>(x);
    }
    return v;
  }
}

TEST(MapOptions, EveryFieldIsDeclaredWithADoc) {
  // 12 SAM + 4 FastSAM + 9 segmenter + 4 describer + 7 graph + 5 clip +
  // 10 keypoints + 8 top-level fields (session_name: issue 26;
  // descriptor_storage: issue 28).
  const std::vector<std::string> names = fields::Names<MapBuildOptions>();
  EXPECT_EQ(names.size(), 59u);
  const std::set<std::string> unique(names.begin(), names.end());
  EXPECT_EQ(unique.size(), names.size());
  for (const char* n : {"segmenter.felzenszwalb_sigma", "segmenter.felzenszwalb_min_size",
                        "segmenter.felzenszwalb_sliver_fraction", "segmenter.sam.stability_score_offset",
                        "segmenter.sam.mask_threshold", "segmenter.sam.crop_nms_thresh",
                        "segmenter.sam.crop_overlap_ratio", "segmenter.sam.crop_n_points_downscale_factor",
                        "segmenter.fastsam.max_detections", "keypoints.mutual", "keypoints.ransac_confidence",
                        "graph.associate_all", "clip.thing_labels", "size_policy", "model_input"})
    EXPECT_TRUE(unique.count(n)) << n;
  for (const fields::Info& i : fields::Infos<MapBuildOptions>()) EXPECT_NE(i.doc, "") << i.name;
}

// Aliases (the names the CLI and Python knew before) are unique, and none
// is another field's flattened name with '.' -> '_' (which front ends
// derive as the declared name).
TEST(MapOptions, AliasesAreUniqueAndNoOtherFieldsName) {
  std::map<std::string, std::string> flat;  // underscored name -> field
  std::map<std::string, std::string> alias_of;
  MapBuildOptions o;
  fields::ForEachField(o, [&](const std::string& name, auto&, const fields::Spec& spec) {
    std::string u = name;
    for (char& c : u)
      if (c == '.') c = '_';
    flat[u] = name;
    if (!*spec.alias) return;
    EXPECT_TRUE(alias_of.emplace(spec.alias, name).second)
        << "alias '" << spec.alias << "' of " << name << " is also " << alias_of[spec.alias] << "'s";
  });
  for (const auto& [alias, field] : alias_of) {
    const auto it = flat.find(alias);
    EXPECT_TRUE(it == flat.end() || it->second == field)
        << "alias '" << alias << "' of " << field << " is the name of " << it->second;
    for (char c : alias) EXPECT_TRUE((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_') << alias;
  }
  // The names front ends knew: spot checks.
  EXPECT_EQ(alias_of.at("segmenter"), "segmenter.method");
  EXPECT_EQ(alias_of.at("descriptor"), "describer.method");
  EXPECT_EQ(alias_of.at("masks"), "segmenter.masks_dir");
  EXPECT_EQ(alias_of.at("descriptors"), "describer.descriptors_dir");
  EXPECT_EQ(alias_of.at("min_area"), "segmenter.min_area_fraction");
  EXPECT_EQ(alias_of.at("window"), "graph.inter_window");
  EXPECT_EQ(alias_of.at("threshold"), "graph.inter_threshold");
  EXPECT_EQ(alias_of.at("intra"), "graph.intra_mode");
  EXPECT_EQ(alias_of.at("width"), "processing_width");
  EXPECT_EQ(alias_of.at("keypoints"), "keypoints.method");
  EXPECT_EQ(alias_of.at("min_link_score"), "keypoints.min_score");
  EXPECT_EQ(alias_of.at("fastsam_conf"), "segmenter.fastsam.confidence");
  EXPECT_EQ(alias_of.at("sam_points_per_side"), "segmenter.sam.points_per_side");
}

// ToJson -> FromJson gives back a non-default value of every field.
TEST(MapOptions, JsonRoundTripsANonDefaultValueOfEveryField) {
  MapBuildOptions o;
  const MapBuildOptions defaults;
  fields::ForEachField(o, [&](const std::string& name, auto& member, const fields::Spec& spec) {
    member = OtherValue(member, name, spec);
  });
  const auto changed = Values(o), before = Values(defaults);
  for (const std::string& name : fields::Names<MapBuildOptions>())
    EXPECT_NE(changed.at(name), before.at(name)) << name << " kept its default";
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  const MapBuildOptions back = MapBuildOptions::FromJson(o.ToJson());
  ExpectSameFields(back, o);
  EXPECT_EQ(back.ToJson(), o.ToJson());
  // The declared layout: one key per field, groups as objects.
  const nlohmann::json j = nlohmann::json::parse(o.ToJson());
  EXPECT_EQ(j.at("segmenter").at("sam").at("crop_overlap_ratio"), o.segmenter.sam.crop_overlap_ratio);
  EXPECT_EQ(j.at("exposure_percentile"), o.exposure_percentile);
  EXPECT_EQ(j.at("size_policy"), "resize");
  EXPECT_EQ(j.at("graph").at("intra_mode"), "complete");
}

// What `robohop map` stored before the options were declared (ToJson of
// 9db149a's map_options.cc for these non-default options, captured from
// that build): read field by field as they were given.
TEST(MapOptions, TheLayoutOldMapsStoredReadsFieldByField) {
  const std::string old_json =
      R"({"clip":{"device":"cuda","model_dir":"/models/clip","stuff":"flag","stuff_labels":["sky","road"],"th)"
      R"(ing_labels":["car","tree"]},"describer":{"descriptors_dir":"/data/desc","device":"cuda","method":"np)"
      R"(y","model_dir":"/models/dino"},"exposure":{"level":180.0,"percentile":90.0},"graph":{"associate_all")"
      R"(:true,"association":"either","close_loop":true,"fallback_edge":false,"inter_threshold":0.5,"inter_wi)"
      R"(ndow":5,"intra_mode":"complete"},"keypoints":{"max_keypoints":500,"method":"orb","min_inliers":8,"mi)"
      R"(n_score":0.25,"min_shared":2,"model":"homography","mutual":false,"ransac_confidence":0.99,"ransac_px)"
      R"(":2.5,"ratio":0.75},"model_input":"processed","photometry":{"normalize":true},"processing_width":640)"
      R"(,"segmenter":{"device":"cuda","fastsam":{"confidence":0.25,"image_size":320,"iou":0.5,"max_detection)"
      R"(s":50},"felzenszwalb_k":500.0,"felzenszwalb_min_size":20,"felzenszwalb_sigma":1.5,"masks_dir":"/data)"
      R"(/masks","method":"coco-rle","min_area_fraction":0.01,"model_dir":"/models/sam","sam":{"box_nms_thres)"
      R"(h":0.5,"crop_n_layers":2,"crop_n_points_downscale_factor":4,"crop_nms_thresh":0.625,"crop_overlap_ra)"
      R"(tio":0.125,"mask_threshold":0.25,"min_mask_region_area":100,"points_per_batch":32,"points_per_side":)"
      R"(16,"pred_iou_thresh":0.5,"stability_score_offset":2.0,"stability_score_thresh":0.75}},"size_policy":)"
      R"("resize"})";
  MapBuildOptions o;
  o.segmenter.method = SegmenterMethod::kCocoRle;
  o.segmenter.model_dir = "/models/sam";
  o.segmenter.device = Device::kCuda;
  o.segmenter.sam.points_per_side = 16;
  o.segmenter.sam.points_per_batch = 32;
  o.segmenter.sam.pred_iou_thresh = 0.5;
  o.segmenter.sam.stability_score_thresh = 0.75;
  o.segmenter.sam.stability_score_offset = 2.0;
  o.segmenter.sam.mask_threshold = 0.25;
  o.segmenter.sam.box_nms_thresh = 0.5;
  o.segmenter.sam.crop_n_layers = 2;
  o.segmenter.sam.crop_nms_thresh = 0.625;
  o.segmenter.sam.crop_overlap_ratio = 0.125;
  o.segmenter.sam.crop_n_points_downscale_factor = 4;
  o.segmenter.sam.min_mask_region_area = 100;
  o.segmenter.fastsam.confidence = 0.25;
  o.segmenter.fastsam.iou = 0.5;
  o.segmenter.fastsam.image_size = 320;
  o.segmenter.fastsam.max_detections = 50;
  o.segmenter.min_area_fraction = 0.01;
  o.segmenter.felzenszwalb_k = 500;
  o.segmenter.felzenszwalb_sigma = 1.5;
  o.segmenter.felzenszwalb_min_size = 20;
  // felzenszwalb_sliver_fraction: not stored then (the default).
  o.segmenter.masks_dir = "/data/masks";
  o.describer.method = DescriberMethod::kNpy;
  o.describer.model_dir = "/models/dino";
  o.describer.device = Device::kCuda;
  o.describer.descriptors_dir = "/data/desc";
  o.graph.intra_mode = IntraMode::kComplete;
  o.graph.inter_window = 5;
  o.graph.inter_threshold = 0.5f;
  o.graph.fallback_edge = false;
  o.graph.close_loop = true;
  o.graph.associate_all = true;
  o.graph.association = Association::kEither;
  o.clip.model_dir = "/models/clip";
  o.clip.device = Device::kCuda;
  o.clip.stuff = "flag";
  o.clip.stuff_labels = {"sky", "road"};
  o.clip.thing_labels = {"car", "tree"};
  o.processing_width = 640;
  o.size_policy = SizePolicy::kResize;
  o.exposure_percentile = 90;
  o.exposure_level = 180;
  o.keypoints.method = keypoints::KeypointMethod::kOrb;
  o.keypoints.max_keypoints = 500;
  o.keypoints.ratio = 0.75f;
  o.keypoints.mutual = false;
  o.keypoints.model = keypoints::VerificationModel::kHomography;
  o.keypoints.ransac_px = 2.5;
  o.keypoints.ransac_confidence = 0.99;
  o.keypoints.min_inliers = 8;
  o.keypoints.min_shared = 2;
  o.keypoints.min_score = 0.25;
  o.normalize_photometry = true;
  o.model_input = "processed";
  const MapBuildOptions read = MapBuildOptions::FromJson(old_json);
  ExpectSameFields(read, o);
  std::string error;
  EXPECT_TRUE(read.IsValid(&error)) << error;
  // Written back in the declared layout, which reads the same.
  ExpectSameFields(MapBuildOptions::FromJson(read.ToJson()), o);
}

// The records of the map files under fuzz/corpus/map_file_fuzz/ (written
// before keypoints, exposure and model_input existed, and one with
// keypoints): they read, are valid, and their models saw processed images.
TEST(MapOptions, OldMapFilesRecordsRead) {
  const std::string one_frame =
      R"({"clip":{"device":"cpu","model_dir":"","stuff":"off","stuff_labels":["floor","ceiling","wall"],)"
      R"("thing_labels":["object"]},"describer":{"descriptors_dir":"","device":"cpu","method":"classical",)"
      R"("model_dir":""},"graph":{"associate_all":false,"close_loop":false,"fallback_edge":true,)"
      R"("inter_threshold":0.949999988079071,"inter_window":3,"intra_mode":"delaunay"},"processing_width":32,)"
      R"("segmenter":{"device":"cpu","fastsam":{"confidence":0.5,"image_size":640,"iou":0.9,"max_detections":300},)"
      R"("felzenszwalb_k":300.0,"felzenszwalb_min_size":50,"felzenszwalb_sigma":0.8,"masks_dir":"",)"
      R"("method":"felzenszwalb","min_area_fraction":0.002,"model_dir":"","sam":{"box_nms_thresh":0.7,)"
      R"("crop_n_layers":0,"crop_n_points_downscale_factor":1,"crop_nms_thresh":0.7,)"
      R"("crop_overlap_ratio":0.3413333333333333,"mask_threshold":0.0,"min_mask_region_area":0,)"
      R"("points_per_batch":64,"points_per_side":32,"pred_iou_thresh":0.88,"stability_score_offset":1.0,)"
      R"("stability_score_thresh":0.95}},"size_policy":"refuse"})";
  MapBuildOptions expected;
  expected.processing_width = 32;
  expected.model_input = "processed";
  MapBuildOptions read = MapBuildOptions::FromJson(one_frame);
  ExpectSameFields(read, expected);
  std::string error;
  EXPECT_TRUE(read.IsValid(&error)) << error;

  const std::string with_keypoints =
      R"({"clip":{"device":"cpu","model_dir":"","stuff":"off","stuff_labels":["floor","ceiling","wall"],)"
      R"("thing_labels":["object"]},"describer":{"descriptors_dir":"","device":"cpu","method":"classical",)"
      R"("model_dir":""},"exposure":{"level":200.0,"percentile":0.0},"graph":{"associate_all":false,)"
      R"("association":"either","close_loop":false,"fallback_edge":true,"inter_threshold":0.949999988079071,)"
      R"("inter_window":3,"intra_mode":"delaunay"},"keypoints":{"max_keypoints":16,"method":"sift",)"
      R"("min_inliers":15,"min_score":0.1,"min_shared":3,"model":"fundamental","mutual":true,)"
      R"("ransac_confidence":0.999,"ransac_px":3.0,"ratio":0.800000011920929},"photometry":{"normalize":false},)"
      R"("processing_width":96,"segmenter":{"device":"cpu","fastsam":{"confidence":0.5,"image_size":640,)"
      R"("iou":0.9,"max_detections":300},"felzenszwalb_k":300.0,"felzenszwalb_min_size":50,)"
      R"("felzenszwalb_sigma":0.8,"masks_dir":"","method":"felzenszwalb","min_area_fraction":0.002,)"
      R"("model_dir":"","sam":{"box_nms_thresh":0.7,"crop_n_layers":0,"crop_n_points_downscale_factor":1,)"
      R"("crop_nms_thresh":0.7,"crop_overlap_ratio":0.3413333333333333,"mask_threshold":0.0,)"
      R"("min_mask_region_area":0,"points_per_batch":64,"points_per_side":32,"pred_iou_thresh":0.88,)"
      R"("stability_score_offset":1.0,"stability_score_thresh":0.95}},"size_policy":"refuse"})";
  expected.processing_width = 96;
  expected.keypoints.method = keypoints::KeypointMethod::kSift;
  expected.keypoints.max_keypoints = 16;
  expected.graph.association = Association::kEither;
  read = MapBuildOptions::FromJson(with_keypoints);
  ExpectSameFields(read, expected);
  EXPECT_TRUE(read.IsValid(&error)) << error;
}

// A map's record is read leniently (keys a newer version wrote are
// ignored); values of the wrong kind are not.
TEST(MapOptions, MapRecordsIgnoreUnknownKeysButNotWrongValues) {
  const MapBuildOptions o =
      MapBuildOptions::FromJson(R"({"graph":{"intra":"delaunay","inter_window":4},"seed":3,"future":{"x":1}})");
  EXPECT_EQ(o.graph.inter_window, 4);
  try {
    MapBuildOptions::FromJson(R"({"graph":{"inter_window":"four"}})");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "map build options: graph.inter_window: a number is expected");
  }
  try {
    MapBuildOptions::FromJson(R"({"size_policy":"stretch"})");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "map build options: size_policy: refuse or resize, got 'stretch'");
  }
  EXPECT_THROW(MapBuildOptions::FromJson("[1, 2]"), Error);
  // User input (fields::FromJson as it is) refuses an unknown key.
  MapBuildOptions strict;
  try {
    fields::FromJson(nlohmann::json::parse(R"({"segmenter":{"methd":"sam"}})"), strict, "options");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "options: unknown option 'segmenter.methd'");
  }
}

TEST(MapOptions, BuildOptionsOfAMap) {
  TopologicalMap map;
  ExpectSameFields(BuildOptionsOf(map), MapBuildOptions{});  // none recorded: the defaults
  EXPECT_EQ(BuildOptionsOf(map).model_input, "original");
  map.build_options_json = R"({"processing_width":64})";
  EXPECT_EQ(BuildOptionsOf(map).processing_width, 64);
  EXPECT_EQ(BuildOptionsOf(map).model_input, "processed");  // a record without it: built before it
  map.build_options_json = "{not json";
  try {
    BuildOptionsOf(map);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string expected = "the map's recorded build options (build_options_json) are not valid JSON";
    EXPECT_EQ(std::string(e.what()).rfind(expected, 0), 0u) << e.what();
  }
}

// IsValid names the fields as the tree flattens them, ranges and
// cross-field rules alike.
TEST(MapOptions, IsValidNamesTheFlattenedField) {
  auto error_of = [](const MapBuildOptions& o) {
    std::string error;
    EXPECT_FALSE(o.IsValid(&error));
    return error;
  };
  MapBuildOptions o;
  o.segmenter.min_area_fraction = 2;
  EXPECT_EQ(error_of(o), "segmenter.min_area_fraction must be in [0, 1), got 2");
  o = {};
  o.segmenter.sam.crop_overlap_ratio = 1;
  EXPECT_EQ(error_of(o), "segmenter.sam.crop_overlap_ratio must be in [0, 1), got 1");
  o = {};
  o.segmenter.method = SegmenterMethod::kCocoRle;
  EXPECT_EQ(error_of(o), "segmenter.masks_dir must be set for method \"coco-rle\"");
  o = {};
  try {  // a method is a declared name: another one is refused as the map's options are read
    MapBuildOptions::FromJson(R"({"segmenter": {"method": "sam2"}})");
    ADD_FAILURE() << "sam2 read";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "map build options: segmenter.method: felzenszwalb, coco-rle, sam or fastsam, got 'sam2'");
  }
  o = {};
  o.describer.method = DescriberMethod::kNpy;
  EXPECT_EQ(error_of(o), "describer.descriptors_dir must be set for method \"npy\"");
  o = {};
  o.graph.inter_window = 0;
  EXPECT_EQ(error_of(o), "graph.inter_window must be >= 1, got 0");
  o = {};
  o.keypoints.ransac_confidence = 1;
  EXPECT_EQ(error_of(o), "keypoints.ransac_confidence must be in (0, 1), got 1");
  o = {};
  o.graph.association = Association::kBoth;
  EXPECT_EQ(error_of(o), "graph.association 'both' needs keypoints.method sift, rootsift or orb");
  o = {};
  o.exposure_level = 0;
  EXPECT_EQ(error_of(o), "exposure_level must be in (0, 255], got 0");
  o = {};
  o.processing_width = 9000;
  EXPECT_EQ(error_of(o), "processing_width must be in [0, 8192], got 9000");
  o = {};
  o.segmenter.sam.mask_threshold = std::numeric_limits<double>::infinity();
  EXPECT_EQ(error_of(o), "segmenter.sam.mask_threshold must be finite, got inf");
  // The caller's masks and descriptors are no choice, but maps record them.
  o = {};
  o.segmenter.method = SegmenterMethod::kCallerMasks;
  o.describer.method = DescriberMethod::kCallerDescriptors;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
}

// The library's defaults did not move with the declaration.
TEST(MapOptions, DefaultsAndPerDescriberThresholdsUnchanged) {
  EXPECT_EQ(MapBuildOptions{}.ToJson(),
            R"({"clip":{"device":"cpu","model_dir":"","stuff":"off","stuff_labels":["floor","ceiling","wall"],)"
            R"("thing_labels":["object"]},"describer":{"descriptors_dir":"","device":"cpu","method":"classical",)"
            R"("model_dir":""},"descriptor_storage":"float32","exposure_level":200.0,"exposure_percentile":0.0,"graph":{"associate_all":false,)"
            R"("association":"descriptor","close_loop":false,"fallback_edge":true,)"
            R"("inter_threshold":0.949999988079071,"inter_window":3,"intra_mode":"delaunay"},"keypoints":)"
            R"({"max_keypoints":1000,"method":"none","min_inliers":15,"min_score":0.1,"min_shared":3,)"
            R"("model":"fundamental","mutual":true,"ransac_confidence":0.999,"ransac_px":3.0,)"
            R"("ratio":0.800000011920929},"model_input":"original","normalize_photometry":false,)"
            R"("processing_width":320,"segmenter":{"device":"cpu","fastsam":{"confidence":0.5,"image_size":640,)"
            R"("iou":0.9,"max_detections":300},"felzenszwalb_k":300.0,"felzenszwalb_min_size":50,)"
            R"("felzenszwalb_sigma":0.8,"felzenszwalb_sliver_fraction":0.2,"masks_dir":"","method":"felzenszwalb",)"
            R"("min_area_fraction":0.002,"model_dir":"","sam":{"box_nms_thresh":0.7,"crop_n_layers":0,)"
            R"("crop_n_points_downscale_factor":1,"crop_nms_thresh":0.7,"crop_overlap_ratio":0.3413333333333333,)"
            R"("mask_threshold":0.0,"min_mask_region_area":0,"points_per_batch":64,"points_per_side":32,)"
            R"("pred_iou_thresh":0.88,"stability_score_offset":1.0,"stability_score_thresh":0.95}},)"
            R"("session_name":"","size_policy":"refuse"})");
  // The defaults as the build before the declaration stored them.
  const std::string old_defaults =
      R"({"clip":{"device":"cpu","model_dir":"","stuff":"off","stuff_labels":["floor","ceiling","wall"],"thin)"
      R"(g_labels":["object"]},"describer":{"descriptors_dir":"","device":"cpu","method":"classical","model_d)"
      R"(ir":""},"exposure":{"level":200.0,"percentile":0.0},"graph":{"associate_all":false,"association":"de)"
      R"(scriptor","close_loop":false,"fallback_edge":true,"inter_threshold":0.949999988079071,"inter_window")"
      R"(:3,"intra_mode":"delaunay"},"keypoints":{"max_keypoints":1000,"method":"none","min_inliers":15,"min_)"
      R"(score":0.1,"min_shared":3,"model":"fundamental","mutual":true,"ransac_confidence":0.999,"ransac_px":)"
      R"(3.0,"ratio":0.800000011920929},"model_input":"original","photometry":{"normalize":false},"processing)"
      R"(_width":320,"segmenter":{"device":"cpu","fastsam":{"confidence":0.5,"image_size":640,"iou":0.9,"max_)"
      R"(detections":300},"felzenszwalb_k":300.0,"felzenszwalb_min_size":50,"felzenszwalb_sigma":0.8,"masks_d)"
      R"(ir":"","method":"felzenszwalb","min_area_fraction":0.002,"model_dir":"","sam":{"box_nms_thresh":0.7,)"
      R"("crop_n_layers":0,"crop_n_points_downscale_factor":1,"crop_nms_thresh":0.7,"crop_overlap_ratio":0.34)"
      R"(13333333333333,"mask_threshold":0.0,"min_mask_region_area":0,"points_per_batch":64,"points_per_side")"
      R"(:32,"pred_iou_thresh":0.88,"stability_score_offset":1.0,"stability_score_thresh":0.95}},"size_policy)"
      R"(":"refuse"})";
  ExpectSameFields(MapBuildOptions::FromJson(old_defaults), MapBuildOptions{});
  EXPECT_FLOAT_EQ(DefaultInterThreshold(DescriberMethod::kClassical), 0.95f);
  EXPECT_FLOAT_EQ(DefaultInterThreshold(DescriberMethod::kDinov2), 0.80f);
  EXPECT_FLOAT_EQ(DefaultInterThreshold(DescriberMethod::kDino), 0.80f);
  EXPECT_FLOAT_EQ(DefaultInterThreshold(DescriberMethod::kClip), 0.90f);
  EXPECT_FLOAT_EQ(DefaultMatchThreshold(DescriberMethod::kClassical), 0.97f);
  EXPECT_FLOAT_EQ(DefaultMatchThreshold(DescriberMethod::kDinov2), 0.85f);
  EXPECT_FLOAT_EQ(DefaultMatchThreshold(DescriberMethod::kClip), 0.92f);
}

}  // namespace
}  // namespace robohop
