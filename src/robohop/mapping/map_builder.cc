#include "robohop/mapping/map_builder.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <ctime>
#include <exception>
#include <filesystem>
#include <limits>
#include <mutex>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/core/limits.h"
#include "robohop/description/photometric.h"
#include "robohop/graph/edges.h"
#include "robohop/models/factory.h"
#include "robohop/models/clip_text_encoder.h"
#include "robohop/queries/stuff.h"

namespace robohop {

cv::Size ProcessingSize(cv::Size source, int processing_width) {
  if (processing_width <= 0 || processing_width == source.width || source.width <= 0) return source;
  const double h = std::round(static_cast<double>(source.height) * processing_width / source.width);
  const double max = std::numeric_limits<int>::max();
  return {processing_width, static_cast<int>(std::clamp(h, 1.0, max))};
}

void RequireProcessableSize(cv::Size source, cv::Size processed, const std::string& what) {
  const InputLimits limits;
  const std::int64_t pixels = std::int64_t{processed.width} * processed.height;
  if (processed.width >= 1 && processed.height >= 1 && processed.width <= limits.max_mask_side &&
      processed.height <= limits.max_mask_side && pixels <= limits.max_mask_pixels)
    return;
  auto size = [](cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); };
  throw Error(what + ": a " + size(source) + " image is processed at " + size(processed) +
              ", over the frame limits (at most " + std::to_string(limits.max_mask_side) +
              " pixels per side and " + std::to_string(limits.max_mask_pixels) +
              " pixels in all); crop or resize the image, or lower the processing width");
}

namespace {
std::string ImageName(const std::string& path) { return path.empty() ? "image" : path; }
}  // namespace

FrameProcessor::FrameProcessor(const MapBuildOptions& options) : options_(options) {
  RequireValid(options_, "invalid map options");
  // The caller's masks / descriptors (SegmenterMethod::kCallerMasks,
  // DescriberMethod::kCallerDescriptors): nothing to load; ProcessImage /
  // Complete say what to give instead.
  if (options_.segmenter.method != SegmenterMethod::kCallerMasks)
    segmenter_ = models::CreateSegmenterAny(options_.segmenter);
  if (options_.describer.method != DescriberMethod::kCallerDescriptors)
    describer_ = models::CreateDescriberAny(options_.describer);
  const ClipMapOptions& c = options_.clip;
  if (!c.model_dir.empty()) {
    DescriberOptions d;
    d.method = DescriberMethod::kClip;
    d.model_dir = c.model_dir;
    d.device = c.device;
    clip_ = models::CreateDescriberAny(d);
  }
  if (c.stuff == "remove") {
    std::vector<std::string> labels = c.stuff_labels;
    labels.insert(labels.end(), c.thing_labels.begin(), c.thing_labels.end());
    stuff_labels_ = models::CreateClipTextEncoder(c.model_dir, c.device)->Encode(labels);
  }
  models_see_source_ = options_.model_input == "original" &&
                       (IsModelMethod(options_.segmenter.method) || IsModelMethod(options_.describer.method) ||
                        clip_ != nullptr);
}

FrameProcessor::~FrameProcessor() = default;

// Precomputed descriptors are named "npy" whatever brought them (the npy
// importer, or robohop.MapBuilder), as maps have always named them.
std::string FrameProcessor::DescriptorName() const { return describer_ ? describer_->Name() : "npy"; }

FrameObservation FrameProcessor::Process(const std::string& path, cv::Size map_size) {
  cv::Mat image = ReadImage(path);
  RequireMapSize(options_, image.size(), map_size, path);
  return ProcessImage(image, path, map_size);
}

void RequireMapSize(const MapBuildOptions& options, cv::Size source, cv::Size map_size, const std::string& what,
                    const std::string& remedy) {
  if (map_size.empty() || options.size_policy != SizePolicy::kRefuse ||
      ProcessingSize(source, options.processing_width) == map_size)
    return;
  throw Error(what + ": image is " + std::to_string(source.width) + "x" + std::to_string(source.height) +
              ", which does not scale to the map's frame size " + std::to_string(map_size.width) + "x" +
              std::to_string(map_size.height) + " (images of one map must share a size; " + remedy + ")");
}

namespace {
// The gain that makes the given percentile of `bgr`'s luminance `level`.
double ExposureGain(const cv::Mat& bgr, double percentile, double level) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  std::array<std::size_t, 256> histogram{};
  for (int y = 0; y < grey.rows; ++y) {
    const auto* row = grey.ptr<std::uint8_t>(y);
    for (int x = 0; x < grey.cols; ++x) ++histogram[row[x]];
  }
  const double rank = percentile / 100.0 * static_cast<double>(grey.total());
  std::size_t seen = 0;
  int value = 255;
  for (int v = 0; v < 256; ++v) {
    seen += histogram[v];
    if (static_cast<double>(seen) >= rank) {
      value = v;
      break;
    }
  }
  return level / std::max(1, value);
}
}  // namespace

PreparedImage FrameProcessor::PrepareImage(const cv::Mat& image_bgr, const std::string& path,
                                           cv::Size processing_size) const {
  Require(!image_bgr.empty() && image_bgr.type() == CV_8UC3,
          path + ": expected a non-empty 8-bit colour image");
  if (processing_size.empty()) processing_size = ProcessingSize(image_bgr.size(), options_.processing_width);
  RequireProcessableSize(image_bgr.size(), processing_size, ImageName(path));
  PreparedImage out;
  cv::Mat& image = out.image;
  if (image_bgr.size() == processing_size) {
    image = image_bgr.clone();
  } else {
    cv::resize(image_bgr, image, processing_size, 0, 0, cv::INTER_AREA);
  }
  // The frame as it came, for the models: normalized as `image` is (the
  // gain and lookup table computed on `image`), into buffers of its own
  // (never the caller's).
  const bool source = models_see_source_ && image_bgr.size() != processing_size;
  if (options_.exposure_percentile > 0) {
    const double gain = ExposureGain(image, options_.exposure_percentile, options_.exposure_level);
    image.convertTo(image, CV_8UC3, gain);
    if (source) image_bgr.convertTo(out.source, CV_8UC3, gain);
  }
  if (options_.normalize_photometry) {
    const cv::Mat lut = PhotometricLut(image);
    cv::Mat normalized;
    cv::LUT(image, lut, normalized);
    image = normalized;
    if (source) {
      cv::Mat s;
      cv::LUT(out.source.empty() ? image_bgr : out.source, lut, s);
      out.source = s;
    }
  }
  if (source && out.source.empty()) out.source = image_bgr.clone();
  return out;
}

FrameObservation FrameProcessor::ProcessImage(const cv::Mat& image_bgr, const std::string& path,
                                              cv::Size processing_size) {
  Require(segmenter_ != nullptr,
          ImageName(path) + ": this map's frames were segmented by the caller (segmenter '" + fields::NameOf(SegmenterMethod::kCallerMasks) +
              "': masks given to robohop.MapBuilder.add_frame), not by a segmenter robohop can run; give "
              "this image's masks and descriptors too (Python: Localizer.localize(image, masks, descriptors), "
              "Navigator.step(masks, descriptors)), or build the map with a segmenter");
  PreparedImage prepared = PrepareImage(image_bgr, path, processing_size);
  std::vector<Segment> segments = segmenter_->SegmentFrame(prepared.image, prepared.source, path);
  Require(!segments.empty(),
          path + ": no segments found (after dropping segments under " +
              std::to_string(options_.segmenter.min_area_fraction * 100) + "% of the image)");
  return Complete(std::move(prepared), std::move(segments), std::nullopt, path);
}

FrameObservation FrameProcessor::Complete(PreparedImage prepared, std::vector<Segment> segments,
                                          std::optional<Matrix> descriptors, const std::string& path) {
  Require(!prepared.image.empty(), path + ": no image");
  const cv::Mat source = std::move(prepared.source);
  FrameObservation obs;
  obs.image = std::move(prepared.image);
  obs.frame.source_path = path;
  obs.frame.width = obs.image.cols;
  obs.frame.height = obs.image.rows;
  obs.segments = std::move(segments);
  if (descriptors) {
    obs.descriptors = std::move(*descriptors);
  } else {
    Require(describer_ != nullptr,
            ImageName(path) + ": this map's descriptors came from the caller (describer '" + fields::NameOf(DescriberMethod::kCallerDescriptors) +
                "': descriptors given to robohop.MapBuilder.add_frame), not from a describer robohop can run; "
                "give this image's descriptors too, of the map's dimension (Python: Localizer.localize(image, "
                "masks, descriptors), Navigator.step(masks, descriptors))");
    obs.descriptors = describer_->DescribeFrame(obs.image, source, obs.segments, path);
  }
  Require(static_cast<std::size_t>(obs.descriptors.rows()) == obs.segments.size(),
          path + ": " + std::to_string(obs.descriptors.rows()) + " descriptors for " +
              std::to_string(obs.segments.size()) + " segments");
  if (clip_) {
    obs.clip = clip_->DescribeFrame(obs.image, source, obs.segments, path);
    if (stuff_labels_.rows() > 0) RemoveStuff(obs);
  }
  if (options_.keypoints.enabled()) obs.keypoints = keypoints::Detect(obs.image, obs.segments, options_.keypoints);
  return obs;
}

void FrameProcessor::RemoveStuff(FrameObservation& obs) const {
  const std::vector<bool> stuff =
      FlagStuff(*obs.clip, stuff_labels_, static_cast<int>(options_.clip.stuff_labels.size()));
  std::vector<Segment> kept;
  std::vector<Eigen::Index> rows;
  for (std::size_t i = 0; i < stuff.size(); ++i) {
    if (stuff[i]) continue;
    kept.push_back(std::move(obs.segments[i]));
    rows.push_back(static_cast<Eigen::Index>(i));
  }
  Matrix desc(static_cast<Eigen::Index>(rows.size()), obs.descriptors.cols());
  Matrix clip(static_cast<Eigen::Index>(rows.size()), obs.clip->cols());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    desc.row(static_cast<Eigen::Index>(r)) = obs.descriptors.row(rows[r]);
    clip.row(static_cast<Eigen::Index>(r)) = obs.clip->row(rows[r]);
  }
  obs.segments = std::move(kept);
  obs.descriptors = std::move(desc);
  obs.clip = std::move(clip);
}

std::vector<FrameObservation> ProcessImageFiles(const std::vector<std::string>& paths,
                                                const MapBuildOptions& options, cv::Size map_size,
                                                const ProgressCallback& progress, int threads,
                                                bool keep_images) {
  std::vector<FrameObservation> out(paths.size());
  if (paths.empty()) return out;
  std::size_t start = 0;
  if (map_size.empty()) {  // the first image fixes the map's size
    FrameProcessor first(options);
    out[0] = first.Process(paths[0]);
    map_size = out[0].image.size();
    if (!keep_images) out[0].image.release();
    start = 1;
    if (progress && !progress(1, paths.size())) throw Error("cancelled");
  }
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min<int>(threads, static_cast<int>(paths.size() - start));
  std::atomic<std::size_t> next{start};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::size_t done = start;
  std::vector<std::exception_ptr> errors(paths.size());
  auto worker = [&]() {
    std::unique_ptr<FrameProcessor> processor;
    try {
      processor = std::make_unique<FrameProcessor>(options);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      errors[start] = std::current_exception();
      stop = true;
      return;
    }
    for (;;) {
      if (stop) return;
      const std::size_t i = next++;
      if (i >= paths.size()) return;
      try {
        out[i] = processor->Process(paths[i], map_size);
        if (!keep_images) out[i].image.release();
      } catch (...) {
        errors[i] = std::current_exception();
        stop = true;
        return;
      }
      std::lock_guard<std::mutex> lock(mutex);
      ++done;
      if (progress && !progress(done, paths.size())) stop = true;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  if (stop) throw Error("cancelled");
  return out;
}

void AppendObservations(TopologicalMap& map, std::vector<FrameObservation> observations) {
  std::size_t total = map.nodes.size();
  Eigen::Index dim = map.descriptors.cols();
  for (const auto& o : observations) {
    total += o.segments.size();
    if (dim == 0) dim = o.descriptors.cols();
    Require(o.descriptors.cols() == dim,
            o.frame.source_path + ": descriptor dimension " + std::to_string(o.descriptors.cols()) +
                " differs from the map's " + std::to_string(dim));
  }
  const bool had_nodes = !map.nodes.empty();
  const bool with_clip = !observations.empty() ? observations.front().clip.has_value() : map.clip.has_value();
  Eigen::Index clip_dim = map.clip ? map.clip->cols() : 0;
  for (const auto& o : observations) {
    Require(o.clip.has_value() == with_clip, o.frame.source_path + ": CLIP vectors missing for some frames");
    if (o.clip && clip_dim == 0) clip_dim = o.clip->cols();
    Require(!o.clip || o.clip->cols() == clip_dim,
            o.frame.source_path + ": CLIP dimension " + std::to_string(o.clip ? o.clip->cols() : 0) +
                " differs from the map's " + std::to_string(clip_dim));
  }
  Require(!had_nodes || observations.empty() || map.clip.has_value() == with_clip,
          map.clip ? "the map has CLIP vectors: append with the same --clip-model"
                   : "the map has no CLIP vectors: cannot append frames with CLIP vectors (drop "
                     "--clip-model, or rebuild the map with it)");
  const bool with_keypoints =
      !observations.empty() ? observations.front().keypoints.has_value() : !map.keypoints.empty();
  for (const auto& o : observations)
    Require(o.keypoints.has_value() == with_keypoints, o.frame.source_path + ": keypoints missing for some frames");
  Require(!had_nodes || observations.empty() || map.keypoints.empty() != with_keypoints,
          !map.keypoints.empty() ? "the map has keypoints: append with the same --keypoints"
                                 : "the map has no keypoints: cannot append frames with keypoints (drop "
                                   "--keypoints, or rebuild the map with it)");
  std::optional<Matrix> clip;
  if (with_clip) {
    clip = Matrix(static_cast<Eigen::Index>(total), clip_dim);
    if (map.clip && map.clip->rows() > 0) clip->topRows(map.clip->rows()) = *map.clip;
  }
  Eigen::Index clip_row = map.clip ? map.clip->rows() : 0;
  for (const auto& o : observations) {
    if (!o.clip || o.clip->rows() == 0) continue;
    clip->middleRows(clip_row, o.clip->rows()) = *o.clip;
    clip_row += o.clip->rows();
  }
  Matrix desc(static_cast<Eigen::Index>(total), dim);
  if (map.descriptors.rows() > 0) desc.topRows(map.descriptors.rows()) = map.descriptors;
  Eigen::Index row = map.descriptors.rows();
  const auto session = static_cast<std::uint32_t>(map.NumSessions() - 1);  // appends continue the last
  for (auto& o : observations) {
    Frame frame = o.frame;
    frame.id = FrameId(static_cast<std::uint32_t>(map.frames.size()));
    frame.session = session;
    map.frames.push_back(frame);
    for (std::size_t s = 0; s < o.segments.size(); ++s) {
      Node n;
      n.id = NodeId(static_cast<std::uint32_t>(map.nodes.size()));
      n.frame = frame.id;
      n.segment_index = static_cast<std::uint32_t>(s);
      n.x = o.segments[s].centroid_x;
      n.y = o.segments[s].centroid_y;
      map.nodes.push_back(n);
      map.segments.push_back(std::move(o.segments[s]));
    }
    if (o.descriptors.rows() > 0) desc.middleRows(row, o.descriptors.rows()) = o.descriptors;
    row += o.descriptors.rows();
    if (o.keypoints) map.keypoints.push_back(std::move(*o.keypoints));
  }
  map.descriptors = std::move(desc);
  if (with_clip) map.clip = std::move(clip);
}

TopologicalMap MapOfObservations(const std::vector<FrameObservation>& observations) {
  std::vector<FrameObservation> copies;
  copies.reserve(observations.size());
  for (const auto& o : observations) {
    FrameObservation c;
    c.frame = o.frame;
    c.segments = o.segments;
    c.descriptors = o.descriptors;
    c.clip = o.clip;
    c.keypoints = o.keypoints;
    copies.push_back(std::move(c));
  }
  TopologicalMap map;
  AppendObservations(map, std::move(copies));
  return map;
}

void BuildEdges(TopologicalMap& map, const GraphOptions& options, FrameId first_new_frame,
                const keypoints::KeypointOptions& keypoints) {
  std::vector<Edge> intra = BuildIntraEdges(map, options.intra_mode, first_new_frame);
  std::vector<Edge> inter = BuildInterEdges(map, options, first_new_frame, keypoints);
  map.edges.insert(map.edges.end(), intra.begin(), intra.end());
  map.edges.insert(map.edges.end(), inter.begin(), inter.end());
}

// Frames are segmented and described here, so the caller's methods
// (SegmenterMethod::kCallerMasks, DescriberMethod::kCallerDescriptors) are
// refused before any work; `refusal` opens the message ("cannot map image
// files with ").
void RequireRunnableMethods(const MapBuildOptions& options, const std::string& refusal) {
  const bool masks = options.segmenter.method == SegmenterMethod::kCallerMasks;
  Require(!masks && options.describer.method != DescriberMethod::kCallerDescriptors,
          refusal +
              (masks ? std::string("segmenter '") + fields::NameOf(options.segmenter.method) + "'"
                     : std::string("describer '") + fields::NameOf(options.describer.method) + "'") +
              ": the masks and descriptors of such frames come from the caller (robohop.MapBuilder.add_frame(image, "
              "masks=..., descriptors=...)); add frames there, or build a new map with a segmenter and describer");
}

namespace {
// Where image files came from: their folder, or their distinct folders
// joined by "; " (in first-seen order).
std::string ImageSource(const std::vector<std::string>& paths) {
  std::vector<std::string> folders;
  for (const std::string& p : paths) {
    std::string folder = std::filesystem::path(p).parent_path().string();
    if (std::find(folders.begin(), folders.end(), folder) == folders.end()) folders.push_back(std::move(folder));
  }
  std::string out;
  for (const std::string& f : folders) out += (out.empty() ? "" : "; ") + f;
  return out;
}
}  // namespace

Session NewMapSession(const MapBuildOptions& options, const std::string& source, const std::string& default_name,
                      const std::string& descriptor_name, std::int64_t descriptor_dim) {
  Session s;
  s.id = NewSessionId();
  s.name = options.session_name.empty() ? default_name : options.session_name;
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char created[32];
  std::strftime(created, sizeof created, "%Y-%m-%dT%H:%M:%SZ", &utc);
  s.created = created;
  s.source = source;
  s.build_options_json = options.ToJson();
  s.descriptor_name = descriptor_name;
  s.descriptor_dim = descriptor_dim;
  return s;
}

Session NewImageFilesSession(const MapBuildOptions& options, const std::vector<std::string>& image_paths,
                             const std::string& descriptor_name, std::int64_t descriptor_dim) {
  Require(!image_paths.empty(), "no images to map");
  const std::string folder = std::filesystem::path(image_paths.front()).parent_path().filename().string();
  return NewMapSession(options, ImageSource(image_paths), folder, descriptor_name, descriptor_dim);
}

TopologicalMap BuildMap(const std::vector<std::string>& image_paths, const MapBuildOptions& options,
                        const ProgressCallback& progress, const TopologicalMap* existing) {
  Require(!image_paths.empty(), "no images to map");
  TopologicalMap map;
  if (existing) map = *existing;
  RequireValid(options, "invalid map options");
  RequireRunnableMethods(options, existing ? "cannot append image files to a map built with "
                                            : "cannot map image files with ");
  // The describer alone names the descriptor (ProcessImageFiles loads the
  // segmenter and CLIP models once per worker).
  const std::string descriptor = models::CreateDescriberAny(options.describer)->Name();
  if (existing && !existing->frames.empty()) {
    // Closing edges join the last frames with the first: new frames would
    // make the stored ones stale, and stored edges are never rewritten.
    Require(!options.graph.close_loop,
            "cannot append frames to a map built with --close-loop (its closing edges would "
            "go stale); rebuild it from all images");
    Require(existing->descriptor_name == descriptor,
            "the map was built with descriptor '" + existing->descriptor_name +
                "', cannot append frames described with '" + descriptor + "'");
  }
  map.descriptor_name = descriptor;
  if (map.build_options_json.empty()) map.build_options_json = options.ToJson();

  cv::Size processing_size;
  if (!map.frames.empty()) processing_size = {map.frames.front().width, map.frames.front().height};
  const FrameId first_new(static_cast<std::uint32_t>(map.frames.size()));
  std::vector<FrameObservation> observations =
      ProcessImageFiles(image_paths, options, processing_size, progress);
  AppendObservations(map, std::move(observations));
  if (map.sessions.empty() && first_new.value == 0)  // a new map: its one session
    map.sessions = {NewImageFilesSession(options, image_paths, map.descriptor_name, map.descriptors.cols())};
  BuildEdges(map, options.graph, first_new, options.keypoints);
  map.Validate();
  return map;
}

TopologicalMap BuildMapFromImages(const std::vector<cv::Mat>& images, const MapBuildOptions& options,
                                  const std::string& source) {
  Require(!images.empty(), "no images to map");
  RequireRunnableMethods(options, "cannot map images with ");
  TopologicalMap map;
  FrameProcessor processor(options);
  map.descriptor_name = processor.DescriptorName();
  map.build_options_json = options.ToJson();
  std::vector<FrameObservation> observations;
  for (std::size_t i = 0; i < images.size(); ++i) {
    FrameObservation obs = processor.ProcessImage(images[i], "");
    obs.image.release();
    observations.push_back(std::move(obs));
  }
  AppendObservations(map, std::move(observations));
  map.sessions = {NewMapSession(options, source, "", map.descriptor_name, map.descriptors.cols())};
  BuildEdges(map, options.graph, FrameId(0), options.keypoints);
  map.Validate();
  return map;
}

}  // namespace robohop
