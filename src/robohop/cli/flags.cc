#include "robohop/cli/flags.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "robohop/core/error.h"
#include "robohop/navigation/navigator.h"

namespace robohop::cli {

namespace {
struct FieldBinding {
  const CLI::Option* option;
  std::string field;
};
std::vector<FieldBinding>& FieldBindings() {
  static std::vector<FieldBinding> bindings;
  return bindings;
}
bool IsFieldChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '.';
}
}  // namespace

CLI::Option* SetsField(CLI::Option* option, const std::string& field) {
  FieldBindings().push_back({option, field});
  return option;
}

namespace {
// The options of `app` and of the subcommands parsed under it.
void ParsedOptions(const CLI::App& app, std::vector<const CLI::Option*>* options) {
  for (const CLI::Option* o : app.get_options()) options->push_back(o);
  for (const CLI::App* sub : app.get_subcommands()) ParsedOptions(*sub, options);
}
}  // namespace

std::string NameFlags(const CLI::App& app, const std::string& message, bool* named) {
  if (named) *named = false;
  std::vector<const CLI::Option*> parsed;
  ParsedOptions(app, &parsed);
  std::string out = message;
  for (const FieldBinding& b : FieldBindings()) {
    if (std::find(parsed.begin(), parsed.end(), b.option) == parsed.end()) continue;
    // Whole tokens only: "layers" must not rewrite "max_layers".
    for (std::size_t at = out.find(b.field); at != std::string::npos;
         at = out.find(b.field, at + 1)) {
      const std::size_t end = at + b.field.size();
      const bool starts = at == 0 || !IsFieldChar(out[at - 1]);
      const bool ends = end == out.size() || !IsFieldChar(out[end]) ||
                        (out[end] == '.' && (end + 1 == out.size() || out[end + 1] == ' '));
      if (!starts || !ends) continue;
      const std::string flag = b.option->get_name();
      out.replace(at, b.field.size(), flag);
      if (named) *named = true;
      at += flag.size() - 1;
    }
  }
  return out;
}

// The rules of these options (ranges, valid names) live in the structs'
// IsValid; the commands check them before any work, and NameFlags turns the
// fields those messages name into these flags.
std::vector<CLI::Option*> AddBuildFlags(CLI::App& app, MapBuildOptions& b) {
  const std::size_t first = app.get_options().size();
  SetsField(app.add_option("--segmenter", b.segmenter.method,
                 "Segmenter: felzenszwalb (built in), coco-rle, or the libtorch models sam, fastsam")
      ->capture_default_str(), "SegmenterOptions.method");
  SetsField(app.add_option("--segmenter-model", b.segmenter.model_dir,
                 "sam/fastsam: model folder (model.json + TorchScript, see tools/export/)"), "SegmenterOptions.model_dir");
  SetsField(app.add_option("--masks", b.segmenter.masks_dir,
                 "coco-rle: folder of <image stem>.json SAM mask files"), "SegmenterOptions.masks_dir");
  SetsField(app.add_option("--min-area", b.segmenter.min_area_fraction,
                 "Drop segments under this fraction of the image")->capture_default_str(), "SegmenterOptions.min_area_fraction");
  SetsField(app.add_option("--felzenszwalb-k", b.segmenter.felzenszwalb_k, "Felzenszwalb scale k")->capture_default_str(), "SegmenterOptions.felzenszwalb_k");
  SetsField(app.add_option("--descriptor,--describer", b.describer.method,
                 "Descriptor: classical (built in), classical-illum (classical with its colour from a "
                 "photometrically normalised image: robust to exposure, colour casts, gamma), npy, or "
                 "the libtorch models dinov2, dino, clip")
      ->capture_default_str(), "DescriberOptions.method");
  SetsField(app.add_option("--describer-model", b.describer.model_dir,
                 "dinov2/dino/clip: model folder (model.json + TorchScript, see tools/export/)"), "DescriberOptions.model_dir");
  SetsField(app.add_option("--clip-model", b.clip.model_dir,
                 "CLIP model folder: store a CLIP vector per node (for query, plan --from-text)"), "ClipMapOptions.model_dir");
  app.add_option_function<std::string>(
         "--device",
         [&b](const std::string& v) {
           b.segmenter.device = v;
           b.describer.device = v;
           b.clip.device = v;
         },
         "Device the models run on: cpu or cuda")
      ->check(CLI::IsMember({"cpu", "cuda"}))->default_str("cpu");
  app.add_flag_function("--remove-stuff", [&b](std::int64_t) { b.clip.stuff = "remove"; },
                        "Drop segments whose CLIP vector best matches a stuff label (needs --clip-model)");
  app.add_flag_function("--flag-stuff", [&b](std::int64_t) { b.clip.stuff = "flag"; },
                        "Keep stuff segments but skip them in queries (needs --clip-model)");
  app.add_option("--stuff-labels", b.clip.stuff_labels, "Stuff labels (default: floor ceiling wall)")
      ->delimiter(',');
  app.add_option("--thing-labels", b.clip.thing_labels, "Thing labels competing with them (default: object)")
      ->delimiter(',');
  SamOptions& sam = b.segmenter.sam;
  SetsField(app.add_option("--sam-points-per-side", sam.points_per_side, "SAM: prompt grid points per side")->capture_default_str(), "SamOptions.points_per_side");
  SetsField(app.add_option("--sam-points-per-batch", sam.points_per_batch, "SAM: prompts decoded together")->capture_default_str(), "SamOptions.points_per_batch");
  SetsField(app.add_option("--sam-pred-iou-thresh", sam.pred_iou_thresh, "SAM: predicted IoU threshold")->capture_default_str(), "SamOptions.pred_iou_thresh");
  SetsField(app.add_option("--sam-stability-thresh", sam.stability_score_thresh, "SAM: stability score threshold")->capture_default_str(), "SamOptions.stability_score_thresh");
  SetsField(app.add_option("--sam-box-nms", sam.box_nms_thresh, "SAM: box NMS IoU threshold")->capture_default_str(), "SamOptions.box_nms_thresh");
  SetsField(app.add_option("--sam-crop-layers", sam.crop_n_layers, "SAM: extra crop layers")->capture_default_str(), "SamOptions.crop_n_layers");
  SetsField(app.add_option("--sam-min-region-area", sam.min_mask_region_area,
                 "SAM: remove mask holes/islands under this many pixels")->capture_default_str(), "SamOptions.min_mask_region_area");
  SetsField(app.add_option("--fastsam-conf", b.segmenter.fastsam.confidence, "FastSAM: confidence threshold")->capture_default_str(), "FastSamOptions.confidence");
  SetsField(app.add_option("--fastsam-iou", b.segmenter.fastsam.iou, "FastSAM: NMS IoU threshold")->capture_default_str(), "FastSamOptions.iou");
  SetsField(app.add_option("--fastsam-imgsz", b.segmenter.fastsam.image_size, "FastSAM: network input size")->capture_default_str(), "FastSamOptions.image_size");
  SetsField(app.add_option("--descriptors", b.describer.descriptors_dir,
                 "npy: folder of <image stem>.npy per-segment descriptors"), "DescriberOptions.descriptors_dir");
  app.add_option_function<std::string>(
         "--intra", [&b](const std::string& v) { b.graph.intra_mode = ParseIntraMode(v); },
         "Intra-image edges: delaunay or complete")
      ->check(CLI::IsMember({"delaunay", "complete", "intra-dt", "intra-all"}))
      ->default_str("delaunay");
  SetsField(app.add_option("--window", b.graph.inter_window, "Inter-image edges join frames t and t+1..t+window")->capture_default_str(), "inter_window");
  CLI::Option* threshold =
      SetsField(app.add_option("--threshold", b.graph.inter_threshold,
                     "Eq. 1 similarity threshold theta (default per descriptor: classical 0.95, "
                     "dinov2/dino 0.80, clip 0.90)"), "inter_threshold");
  app.parse_complete_callback([&b, threshold] {
    if (threshold->count() == 0) b.graph.inter_threshold = DefaultInterThreshold(b.describer.method);
  });
  app.add_flag("!--no-fallback", b.graph.fallback_edge,
               "Do not keep the best pair when two consecutive frames get no inter edge");
  app.add_flag("--close-loop", b.graph.close_loop,
               "Associate the last frames with the first (panoramas split into frames)");
  SetsField(app.add_option("--width", b.processing_width, "Processing width in pixels (0: native size)")->capture_default_str(), "processing_width");
  SetsField(app.add_option("--exposure-percentile", b.exposure_percentile,
                           "Automatic exposure: scale each image so that this percentile of its luminance "
                           "becomes --exposure-level (0: off)")
                ->capture_default_str(),
            "exposure_percentile");
  SetsField(app.add_option("--exposure-level", b.exposure_level, "Automatic exposure: the target luminance")
                ->capture_default_str(),
            "exposure_level");
  AddKeypointFlags(app, b);
  app.add_flag("--normalize-photometry", b.normalize_photometry,
               "Normalise each image's exposure, white balance and gamma before segmentation and "
               "description (the per-channel median and the contrast spread to fixed targets)");
  app.add_flag_function(
      "--resize", [&b](std::int64_t) { b.size_policy = SizePolicy::kResize; },
      "Resize images whose size differs from the first image's instead of refusing them");
  const std::vector<CLI::Option*> all = app.get_options();
  return {all.begin() + static_cast<std::ptrdiff_t>(first), all.end()};
}

void AddKeypointFlags(CLI::App& app, MapBuildOptions& b) {
  keypoints::KeypointOptions& kp = b.keypoints;
  SetsField(app.add_option("--keypoints", kp.method,
                           "Local features per frame: none, sift, rootsift or orb (stored in the map; for "
                           "--association and keypoint verification)")
                ->capture_default_str(),
            "KeypointOptions.method");
  SetsField(app.add_option("--max-keypoints", kp.max_keypoints, "Keypoints kept per image")->capture_default_str(),
            "KeypointOptions.max_keypoints");
  SetsField(app.add_option("--keypoint-ratio", kp.ratio, "Keypoint matching: Lowe's ratio test")->capture_default_str(),
            "KeypointOptions.ratio");
  SetsField(app.add_option("--keypoint-model", kp.model,
                           "Keypoint verification: fundamental, homography or none")
                ->capture_default_str(),
            "KeypointOptions.model");
  SetsField(app.add_option("--ransac-px", kp.ransac_px, "Keypoint verification: RANSAC inlier threshold (pixels)")
                ->capture_default_str(),
            "KeypointOptions.ransac_px");
  SetsField(app.add_option("--min-inliers", kp.min_inliers, "Keypoint verification: fewest verified matches of a frame pair")
                ->capture_default_str(),
            "KeypointOptions.min_inliers");
  SetsField(app.add_option("--min-shared", kp.min_shared, "Keypoint links: fewest verified matches two segments share")
                ->capture_default_str(),
            "KeypointOptions.min_shared");
  SetsField(app.add_option("--min-link-score", kp.min_score,
                           "Keypoint links: fewest shared matches per keypoint of the sparser segment")
                ->capture_default_str(),
            "KeypointOptions.min_score");
  SetsField(app.add_option_function<std::string>(
                   "--association",
                   [&b](const std::string& v) { b.graph.association = ParseAssociation(v, "--association"); },
                   "Inter-image edges: descriptor (Eq. 1), keypoints (segments sharing verified keypoint matches), "
                   "either (the union) or both (Eq. 1 edges the keypoints confirm); all but descriptor need "
                   "--keypoints")
                ->default_str("descriptor")
                ->check(CLI::Validator(  // the names' one home is ParseAssociation
                    [](std::string& v) {
                      const std::string option = "--association";
                      try {
                        ParseAssociation(v, option);
                      } catch (const Error& e) {  // CLI11 names the option itself
                        return std::string(e.what()).substr(option.size() + 2);
                      }
                      return std::string();
                    },
                    "descriptor|keypoints|either|both")),
            "GraphOptions.association");
}

void AddPlanningGraphFlags(CLI::App& app, navigation::NavigationMapOptions& options) {
  app.add_option("--retriangulate", options.retriangulate,
                 "Planning graph: triangulate each frame's nodes other than stuff anew (true), or drop "
                 "stuff's edges from the map's (false)")
      ->capture_default_str();
  app.add_option("--stuff-area-fraction", options.stuff_area_fraction,
                 "Stuff (left out of the planning graph, so no goal): nodes covering more than this "
                 "fraction of their frame")
      ->check(CLI::Range(1e-9, 1.0))->capture_default_str();
  app.add_option("--stuff-width-fraction", options.stuff_width_fraction,
                 "Stuff: nodes whose box is wider than this fraction of their frame")
      ->check(CLI::Range(1e-9, 1.0))->capture_default_str();
}

void AddControllerFlag(CLI::App& app, navigation::NavigatorOptions& options) {
  app.add_option_function<std::vector<std::string>>(
         "--controller",
         [&options](const std::vector<std::string>& settings) {
           for (const std::string& setting : settings) {
             const std::size_t eq = setting.find('=');
             if (eq == std::string::npos || eq == 0 || eq + 1 == setting.size())
               throw CLI::ValidationError("--controller", "expected NAME=VALUE, got '" + setting + "'");
             const std::string name = setting.substr(0, eq), text = setting.substr(eq + 1);
             std::string error;
             try {
               navigation::SetNavigatorOption(options, name, text);  // parses text as declared
             } catch (const Error& e) {
               throw CLI::ValidationError("--controller", e.what());
             }
             if (!options.IsValid(&error)) throw CLI::ValidationError("--controller", name + ": " + error);
           }
         },
         "Any controller option, NAME=VALUE (continuous.tau=6, discrete.done_frames=2, ...; repeatable); "
         "applied after the other flags")
      ->delimiter(',')
      ->type_name("NAME=VALUE");
}

std::vector<std::string> GivenOptions(const std::vector<CLI::Option*>& options) {
  std::vector<std::string> given;
  for (const CLI::Option* o : options) {
    if (o->count() == 0) continue;
    std::string typed = o->get_name();
    for (const std::string& v : o->results()) {
      if (o->get_type_size() != 0) typed += " " + v;
    }
    given.push_back(typed);
  }
  return given;
}

void AddThreadsFlag(CLI::App& app, int& threads) {
  app.add_option("--threads", threads, "Worker threads for image processing (0: all cores)")
      ->check(CLI::Range(0, 256))->capture_default_str();
}

void AddEndpointFlags(CLI::App& app, PlanEndpoints& e) {
  app.add_option_function<std::uint32_t>("--from", [&e](std::uint32_t v) { e.from_node = v; },
                                         "Start node id");
  app.add_option_function<std::uint32_t>("--to", [&e](std::uint32_t v) { e.to_node = v; },
                                         "Goal node id");
  app.add_option_function<std::uint32_t>("--from-frame", [&e](std::uint32_t v) { e.from_frame = v; },
                                         "Start from the cheapest node of this frame");
  app.add_option_function<std::uint32_t>("--to-frame", [&e](std::uint32_t v) { e.to_frame = v; },
                                         "End at the cheapest node of this frame");
  app.add_option("--from-text", e.from_text, "Start at the node best matching this text (CLIP)");
  app.add_option("--to-text", e.to_text, "End at the node best matching this text (CLIP)");
  app.add_option("--clip-model", e.clip_model,
                 "CLIP model folder for --from-text/--to-text (default: the map's)");
  app.add_option("--device", e.device, "Device for the CLIP text encoder: cpu or cuda")
      ->check(CLI::IsMember({"cpu", "cuda"}))->capture_default_str();
}

void AddModeFlag(CLI::App& app, PlanMode& mode) {
  app.add_option_function<std::string>(
         "--mode", [&mode](const std::string& v) { mode = ParsePlanMode(v); },
         "Planning mode: intra-dt, intra-all or da-all")
      ->check(CLI::IsMember({"intra-dt", "intra-all", "da-all"}))
      ->default_str("intra-dt");
}

namespace {

// "" when `v` is a plain decimal integer: an optional sign, then digits
// without a leading zero (a lone "0" is fine).
std::string CheckDecimal(const std::string& v) {
  std::size_t i = (!v.empty() && (v[0] == '-' || v[0] == '+')) ? 1 : 0;
  if (i == v.size()) return "'" + v + "' is not a number";
  for (std::size_t k = i; k < v.size(); ++k)
    if (v[k] < '0' || v[k] > '9') return "'" + v + "' is not a decimal integer";
  if (v[i] == '0' && v.size() > i + 1) return "'" + v + "': no leading zeros (decimal integers only)";
  return "";
}

std::string CheckFinite(const std::string& v) {
  if (v.empty()) return "'' is not a number";
  for (char c : v)
    if (c == 'x' || c == 'X') return "'" + v + "' is not a decimal number";
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (end != v.c_str() + v.size()) return "'" + v + "' is not a number";
  if (!std::isfinite(d)) return "'" + v + "' is not a finite number";
  return "";
}

}  // namespace

void MakeNumbersStrict(CLI::App& app) {
  for (CLI::Option* o : app.get_options()) {
    const std::string type = o->get_type_name();
    const bool integer = type.find("INT") != std::string::npos;
    const bool real = type.find("FLOAT") != std::string::npos;
    if (!integer && !real) continue;
    o->check(CLI::Validator(
        [integer](std::string& value) { return integer ? CheckDecimal(value) : CheckFinite(value); }, "",
        "strict number"));
  }
  for (CLI::App* sub : app.get_subcommands({})) MakeNumbersStrict(*sub);
}

}  // namespace robohop::cli
