#include "robohop/mapping/map_builder.h"

#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/graph/edges.h"

namespace robohop {

bool MapBuildOptions::IsValid(std::string* error) const {
  std::string sub;
  if (!segmenter.IsValid(&sub)) { if (error) *error = sub; return false; }
  if (!describer.IsValid(&sub)) { if (error) *error = sub; return false; }
  if (!graph.IsValid(&sub)) { if (error) *error = sub; return false; }
  if (processing_width < 0 || processing_width > 8192) {
    if (error) *error = "processing_width must be in [0, 8192], got " + std::to_string(processing_width);
    return false;
  }
  return true;
}

std::string MapBuildOptions::ToJson() const {
  nlohmann::json j;
  j["segmenter"] = {{"method", segmenter.method},
                    {"min_area_fraction", segmenter.min_area_fraction},
                    {"felzenszwalb_k", segmenter.felzenszwalb_k},
                    {"felzenszwalb_sigma", segmenter.felzenszwalb_sigma},
                    {"felzenszwalb_min_size", segmenter.felzenszwalb_min_size},
                    {"masks_dir", segmenter.masks_dir}};
  j["describer"] = {{"method", describer.method}, {"descriptors_dir", describer.descriptors_dir}};
  j["graph"] = {{"intra_mode", IntraModeName(graph.intra_mode)},
                {"inter_window", graph.inter_window},
                {"inter_threshold", graph.inter_threshold},
                {"fallback_edge", graph.fallback_edge},
                {"close_loop", graph.close_loop},
                {"associate_all", graph.associate_all}};
  j["processing_width"] = processing_width;
  j["size_policy"] = size_policy == SizePolicy::kRefuse ? "refuse" : "resize";
  return j.dump();
}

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
      o.segmenter.method = s.value("method", o.segmenter.method);
      o.segmenter.min_area_fraction = s.value("min_area_fraction", o.segmenter.min_area_fraction);
      o.segmenter.felzenszwalb_k = s.value("felzenszwalb_k", o.segmenter.felzenszwalb_k);
      o.segmenter.felzenszwalb_sigma = s.value("felzenszwalb_sigma", o.segmenter.felzenszwalb_sigma);
      o.segmenter.felzenszwalb_min_size = s.value("felzenszwalb_min_size", o.segmenter.felzenszwalb_min_size);
      o.segmenter.masks_dir = s.value("masks_dir", o.segmenter.masks_dir);
    }
    if (j.contains("describer")) {
      const auto& d = j["describer"];
      o.describer.method = d.value("method", o.describer.method);
      o.describer.descriptors_dir = d.value("descriptors_dir", o.describer.descriptors_dir);
    }
    if (j.contains("graph")) {
      const auto& g = j["graph"];
      o.graph.intra_mode = ParseIntraMode(g.value("intra_mode", std::string("delaunay")));
      o.graph.inter_window = g.value("inter_window", o.graph.inter_window);
      o.graph.inter_threshold = g.value("inter_threshold", o.graph.inter_threshold);
      o.graph.fallback_edge = g.value("fallback_edge", o.graph.fallback_edge);
      o.graph.close_loop = g.value("close_loop", o.graph.close_loop);
      o.graph.associate_all = g.value("associate_all", o.graph.associate_all);
    }
    o.processing_width = j.value("processing_width", o.processing_width);
    o.size_policy = j.value("size_policy", std::string("refuse")) == "resize" ? SizePolicy::kResize
                                                                            : SizePolicy::kRefuse;
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("map build options have a wrong field: ") + e.what());
  }
  return o;
}

cv::Size ProcessingSize(cv::Size source, int processing_width) {
  if (processing_width <= 0 || processing_width == source.width) return source;
  const int h = std::max(1, static_cast<int>(std::lround(
                                static_cast<double>(source.height) * processing_width / source.width)));
  return {processing_width, h};
}

FrameProcessor::FrameProcessor(const MapBuildOptions& options) : options_(options) {
  std::string error;
  Require(options_.IsValid(&error), "invalid map options: " + error);
  segmenter_ = CreateSegmenter(options_.segmenter);
  describer_ = CreateDescriber(options_.describer);
}

FrameProcessor::~FrameProcessor() = default;

std::string FrameProcessor::DescriptorName() const { return describer_->Name(); }

FrameObservation FrameProcessor::Process(const std::string& path, cv::Size map_size) {
  cv::Mat image = ReadImage(path);
  const cv::Size own = ProcessingSize(image.size(), options_.processing_width);
  if (!map_size.empty() && own != map_size && options_.size_policy == SizePolicy::kRefuse) {
    throw Error(path + ": image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                ", which does not scale to the map's frame size " + std::to_string(map_size.width) +
                "x" + std::to_string(map_size.height) +
                " (images of one map must share a size; pass --resize to force it)");
  }
  return ProcessImage(image, path, map_size);
}

FrameObservation FrameProcessor::ProcessImage(const cv::Mat& image_bgr, const std::string& path,
                                              cv::Size processing_size) {
  Require(!image_bgr.empty() && image_bgr.type() == CV_8UC3,
          path + ": expected a non-empty 8-bit colour image");
  if (processing_size.empty()) processing_size = ProcessingSize(image_bgr.size(), options_.processing_width);
  FrameObservation obs;
  if (image_bgr.size() == processing_size) {
    obs.image = image_bgr.clone();
  } else {
    cv::resize(image_bgr, obs.image, processing_size, 0, 0, cv::INTER_AREA);
  }
  obs.frame.source_path = path;
  obs.frame.width = processing_size.width;
  obs.frame.height = processing_size.height;
  obs.segments = segmenter_->Segment(obs.image, path);
  Require(!obs.segments.empty(),
          path + ": no segments found (after dropping segments under " +
              std::to_string(options_.segmenter.min_area_fraction * 100) + "% of the image)");
  obs.descriptors = describer_->Describe(obs.image, obs.segments, path);
  Require(static_cast<std::size_t>(obs.descriptors.rows()) == obs.segments.size(),
          path + ": describer returned " + std::to_string(obs.descriptors.rows()) +
              " descriptors for " + std::to_string(obs.segments.size()) + " segments");
  return obs;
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
  Matrix desc(static_cast<Eigen::Index>(total), dim);
  if (map.descriptors.rows() > 0) desc.topRows(map.descriptors.rows()) = map.descriptors;
  Eigen::Index row = map.descriptors.rows();
  for (auto& o : observations) {
    Frame frame = o.frame;
    frame.id = FrameId(static_cast<std::uint32_t>(map.frames.size()));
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
  }
  map.descriptors = std::move(desc);
}

TopologicalMap MapOfObservations(const std::vector<FrameObservation>& observations) {
  std::vector<FrameObservation> copies;
  copies.reserve(observations.size());
  for (const auto& o : observations) {
    FrameObservation c;
    c.frame = o.frame;
    c.segments = o.segments;
    c.descriptors = o.descriptors;
    copies.push_back(std::move(c));
  }
  TopologicalMap map;
  AppendObservations(map, std::move(copies));
  return map;
}

void BuildEdges(TopologicalMap& map, const GraphOptions& options, FrameId first_new_frame) {
  std::vector<Edge> intra = BuildIntraEdges(map, options.intra_mode, first_new_frame);
  std::vector<Edge> inter = BuildInterEdges(map, options, first_new_frame);
  map.edges.insert(map.edges.end(), intra.begin(), intra.end());
  map.edges.insert(map.edges.end(), inter.begin(), inter.end());
}

TopologicalMap BuildMap(const std::vector<std::string>& image_paths, const MapBuildOptions& options,
                        const ProgressCallback& progress, const TopologicalMap* existing) {
  Require(!image_paths.empty(), "no images to map");
  TopologicalMap map;
  if (existing) map = *existing;
  FrameProcessor processor(options);
  if (existing && !existing->frames.empty()) {
    // Closing edges join the last frames with the first: new frames would
    // make the stored ones stale, and stored edges are never rewritten.
    Require(!options.graph.close_loop,
            "cannot append frames to a map built with --close-loop (its closing edges would "
            "go stale); rebuild it from all images");
    Require(existing->descriptor_name == processor.DescriptorName(),
            "the map was built with descriptor '" + existing->descriptor_name +
                "', cannot append frames described with '" + processor.DescriptorName() + "'");
  }
  map.descriptor_name = processor.DescriptorName();
  if (map.build_options_json.empty()) map.build_options_json = options.ToJson();

  cv::Size processing_size;
  if (!map.frames.empty()) processing_size = {map.frames.front().width, map.frames.front().height};
  const FrameId first_new(static_cast<std::uint32_t>(map.frames.size()));
  std::vector<FrameObservation> observations =
      ProcessImageFiles(image_paths, options, processing_size, progress);
  AppendObservations(map, std::move(observations));
  BuildEdges(map, options.graph, first_new);
  map.Validate();
  return map;
}

TopologicalMap BuildMapFromImages(const std::vector<cv::Mat>& images, const MapBuildOptions& options) {
  Require(!images.empty(), "no images to map");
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
  BuildEdges(map, options.graph, FrameId(0));
  map.Validate();
  return map;
}

}  // namespace robohop
