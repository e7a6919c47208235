// The viewer's API: routing, parameter checks, the JSON and PNG answers.
#include "robohop/server/viewer_api.h"

#include <algorithm>
#include <cstdio>
#include <array>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <regex>
#include <sstream>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/core/rle.h"
#include "robohop/localization/localizer.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/mapping/map_clip.h"
#include "robohop/planning/planner.h"
#include "robohop/queries/answer.h"
#include "robohop/report/query.h"
#include "robohop/report/report.h"
#include "robohop/server/web_assets.h"
#include "robohop/visualization/draw.h"

namespace robohop::server {

namespace fs = std::filesystem;

const WebAsset* FindWebAsset(const std::string& path) {
  const std::string p = path == "/" ? "/index.html" : path;
  for (std::size_t i = 0; i < kNumWebAssets; ++i)
    if (p == kWebAssets[i].path) return &kWebAssets[i];
  return nullptr;
}

bool ViewerOptions::IsValid(std::string* error) const { return fields::CheckRanges(*this, error); }

ApiResponse ErrorResponse(int status, const std::string& message) {
  return {status, "application/json", Json{{"error", message}}.dump(-1, ' ', false, Json::error_handler_t::replace)};
}

namespace {

// A request error: answered with `status` and the message.
struct HttpError : Error {
  HttpError(int status, const std::string& message) : Error(message), status(status) {}
  int status;
};

ApiResponse JsonResponse(const Json& j) {
  return {200, "application/json", j.dump(-1, ' ', false, Json::error_handler_t::replace)};
}

ApiResponse PngResponse(const std::vector<std::uint8_t>& png) {
  return {200, "image/png", std::string(png.begin(), png.end())};
}

// A decimal id below `end` (no sign, no leading zeros, at most 10 digits).
// Malformed: 400; out of range: 404 naming `what` and the range.
std::uint32_t ParseId(const std::string& s, std::size_t end, const char* what) {
  const bool digits = !s.empty() && s.size() <= 10 && std::all_of(s.begin(), s.end(), [](char c) {
    return c >= '0' && c <= '9';
  });
  if (!digits || (s.size() > 1 && s[0] == '0'))
    throw HttpError(400, fmt::format("{} '{}' is not a decimal id", what, s.substr(0, 40)));
  const std::uint64_t v = std::stoull(s);
  if (v >= end)
    throw HttpError(404, end == 0 ? fmt::format("{} {}: there are none", what, v)
                                  : fmt::format("{} {}: ids are 0..{}", what, v, end - 1));
  return static_cast<std::uint32_t>(v);
}

const std::string* Param(const std::map<std::string, std::string>& params, const std::string& name) {
  const auto it = params.find(name);
  return it == params.end() ? nullptr : &it->second;
}

std::vector<std::string> SplitPath(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (path[i] == '/') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += path[i];
    }
  }
  parts.push_back(cur);
  return parts;
}

std::string ReadSmallFile(const fs::path& path, std::size_t max_bytes) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  Require(!ec && size <= max_bytes,
          path.string() + ": " + (ec ? "cannot read" : "larger than " + std::to_string(max_bytes) + " bytes"));
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  Require(in.good() || in.eof(), path.string() + ": cannot read");
  return ss.str();
}

}  // namespace

struct ViewerApi::Impl {
  std::shared_ptr<const TopologicalMap> map;
  std::string name;
  ViewerOptions options;
  ViewerHooks hooks;
  MapBuildOptions build;
  // Per node: its intra neighbours (node, similarity), and its neighbours
  // in other images: inter (same session) and cross-session (issue 26).
  struct Link {
    std::uint32_t node;
    float similarity;
    EdgeType type;
  };
  std::vector<std::vector<std::pair<std::uint32_t, float>>> intra;
  std::vector<std::vector<Link>> inter;
  // The frame pairs joined by cross-session edges, ordered by frame:
  // (frame a < frame b) -> (edges, best similarity), for /api/session_links.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::pair<std::size_t, float>> session_links;

  // Planners per mode, made on first use (DA-All recomputes edges).
  mutable std::array<std::once_flag, 3> planner_once;
  mutable std::array<std::unique_ptr<Planner>, 3> planners;

  // Localization, made on first use; the processor is used by one request
  // at a time.
  mutable std::once_flag localizer_once;
  mutable std::unique_ptr<Localizer> localizer;
  mutable std::mutex processor_mutex;
  mutable std::unique_ptr<FrameProcessor> processor;

  // The text encoder of /api/query, used by one request at a time.
  mutable std::mutex query_mutex;

  // Frame PNGs by (frame, kind), while under options.png_cache_bytes.
  mutable std::mutex cache_mutex;
  mutable std::unordered_map<std::uint64_t, std::shared_ptr<const std::vector<std::uint8_t>>> png_cache;
  mutable std::size_t cache_bytes = 0;

  // The replay: frame files in step order, and the run's JSON (or null).
  std::vector<fs::path> replay_frames;
  fs::path replay_topdown;
  Json replay_run;

  const TopologicalMap& Map() const { return *map; }

  const Planner& PlannerFor(PlanMode mode) const {
    const auto i = static_cast<std::size_t>(mode);
    if (mode == PlanMode::kDaAll && map->descriptors.cols() == 0)
      throw HttpError(400, "da-all needs the map's descriptors, which this map lacks");
    std::call_once(planner_once[i], [&] { planners[i] = std::make_unique<Planner>(*map, mode); });
    return *planners[i];
  }

  std::shared_ptr<const std::vector<std::uint8_t>> CachedPng(
      FrameId f, int kind, const std::function<std::vector<std::uint8_t>()>& make) const {
    const std::uint64_t key = (std::uint64_t{f.value} << 8) | static_cast<std::uint64_t>(kind);
    {
      std::lock_guard<std::mutex> lock(cache_mutex);
      if (auto it = png_cache.find(key); it != png_cache.end()) return it->second;
    }
    auto png = std::make_shared<const std::vector<std::uint8_t>>(make());
    std::lock_guard<std::mutex> lock(cache_mutex);
    if (cache_bytes + png->size() <= options.png_cache_bytes && png_cache.emplace(key, png).second)
      cache_bytes += png->size();
    return png;
  }

  ApiResponse Info() const {
    const TopologicalMap& m = Map();
    Json frames = Json::array();
    for (const Frame& f : m.frames) {
      const auto [first, end] = m.FrameNodes(f.id);
      frames.push_back({{"frame", f.id.value}, {"width", f.width}, {"height", f.height},
                        {"first_node", first.value}, {"nodes", end.value - first.value},
                        {"session", f.session}});  // an index into "sessions" (report::MapSummaryJson)
    }
    // The map summary's keys (report::MapSummaryJson, as `robohop info`),
    // then what this server offers. "descriptor" and "clip" are the old
    // names of descriptor_name and has_clip, kept for one release.
    Json j = report::MapSummaryJson(report::Summarize(m));
    j["map"] = name;
    j["descriptor"] = m.descriptor_name;
    j["clip"] = m.clip.has_value();
    j["query"] = static_cast<bool>(hooks.clip);
    j["query_unavailable"] = hooks.clip ? "" : hooks.query_unavailable;
    j["localize"] = m.descriptors.cols() > 0;
    j["replay_steps"] = replay_frames.size();
    j["modes"] = {"intra-dt", "intra-all", "da-all"};
    j["max_upload_bytes"] = options.max_upload_bytes;
    j["frame_list"] = frames;
    return JsonResponse(j);
  }

  ApiResponse FrameJson(FrameId f) const {
    const TopologicalMap& m = Map();
    const auto [first, end] = m.FrameNodes(f);
    Json segments = Json::array(), intra_edges = Json::array(), inter_edges = Json::array();
    for (std::uint32_t n = first.value; n < end.value; ++n) {
      const Node& node = m.nodes[n];
      const Segment& s = m.segments[n];
      segments.push_back({{"node", n},
                          {"segment", node.segment_index},
                          {"x", node.x},
                          {"y", node.y},
                          {"area", s.area},
                          {"bbox", {s.bbox.x, s.bbox.y, s.bbox.width, s.bbox.height}},
                          {"intra_degree", intra[n].size()},
                          {"inter_degree", std::count_if(inter[n].begin(), inter[n].end(),
                                                         [](const Link& l) { return l.type == EdgeType::kInter; })},
                          {"cross_session_degree", std::count_if(inter[n].begin(), inter[n].end(), [](const Link& l) {
                             return l.type == EdgeType::kCrossSession;
                           })},
                          {"key", report::NodeKeyJson(m, NodeId(n))}});
      for (const auto& [other, sim] : intra[n])
        if (other > n) intra_edges.push_back({n, other});
      // The stored edge's type: "inter" or "cross-session".
      for (const Link& l : inter[n])
        inter_edges.push_back({{"node", n}, {"neighbor", l.node}, {"frame", m.nodes[l.node].frame.value},
                               {"session", m.frames[m.nodes[l.node].frame.value].session},
                               {"similarity", l.similarity}, {"type", EdgeTypeName(l.type)}});
    }
    return JsonResponse({{"frame", f.value},
                         {"width", m.frames[f.value].width},
                         {"height", m.frames[f.value].height},
                         {"first_node", first.value},
                         {"session", report::SessionRefJson(m, m.frames[f.value].session)},
                         {"segments", segments},
                         {"intra_edges", intra_edges},
                         {"inter_edges", inter_edges}});
  }

  // The frame pairs joined by cross-session edges (a merged map's links
  // between its traversals): [{"a", "b", "edges", "similarity"}] by frame,
  // "a" the earlier frame; "edges" their total.
  ApiResponse SessionLinks() const {
    const TopologicalMap& m = Map();
    Json pairs = Json::array();
    std::size_t edges = 0;
    for (const auto& [frames, link] : session_links) {
      pairs.push_back({{"a", frames.first}, {"b", frames.second},
                       {"session_a", m.frames[frames.first].session}, {"session_b", m.frames[frames.second].session},
                       {"edges", link.first}, {"similarity", link.second}});
      edges += link.first;
    }
    return JsonResponse({{"sessions", m.NumSessions()}, {"edges", edges}, {"pairs", pairs}});
  }

  std::vector<std::uint8_t> LabelsPng(FrameId f) const {
    const TopologicalMap& m = Map();
    const Frame& frame = m.frames[f.value];
    cv::Mat labels(frame.height, frame.width, CV_8UC3, cv::Scalar(0, 0, 0));
    const auto [first, end] = m.FrameNodes(f);
    std::vector<std::uint32_t> order;
    for (std::uint32_t n = first.value; n < end.value; ++n) order.push_back(n);
    // Larger segments first, so smaller ones stay visible on top.
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return m.segments[a].area > m.segments[b].area; });
    for (std::uint32_t n : order) {
      const cv::Mat mask = DecodeMask(m.segments[n].mask);
      if (mask.size() != labels.size()) continue;  // a map loaded without masks
      const std::uint32_t label = n - first.value + 1;
      labels.setTo(cv::Scalar(0, (label >> 8) & 255, label & 255), mask);  // B, G, R
    }
    return EncodePng(labels);
  }

  PlanResult PlanOf(const std::map<std::string, std::string>& params, PlanMode* mode) const {
    const std::string* mode_text = Param(params, "mode");
    try {
      *mode = mode_text ? ParsePlanMode(*mode_text) : PlanMode::kIntraDt;
    } catch (const Error& e) {
      throw HttpError(400, e.what());
    }
    const Planner& planner = PlannerFor(*mode);
    auto side = [&](const char* node_key, const char* frame_key) {
      const std::string* node = Param(params, node_key);
      const std::string* frame = Param(params, frame_key);
      if ((node == nullptr) == (frame == nullptr))
        throw HttpError(400, fmt::format("give exactly one of {} and {}", node_key, frame_key));
      if (node) return std::vector<NodeId>{NodeId(ParseId(*node, Map().NumNodes(), node_key))};
      const std::vector<NodeId> nodes = planner.NodesOfFrame(FrameId(ParseId(*frame, Map().NumFrames(), frame_key)));
      if (nodes.empty()) throw HttpError(400, fmt::format("{} {}: the frame has no nodes", frame_key, *frame));
      return nodes;
    };
    const auto sources = side("from", "from_frame");
    const auto targets = side("to", "to_frame");
    return planner.Plan(sources, targets);
  }

  ApiResponse Plan(const std::map<std::string, std::string>& params) const {
    PlanMode mode;
    const PlanResult plan = PlanOf(params, &mode);
    Json j = report::PlanJson(Map(), plan, mode);
    Json frames = Json::array();
    for (FrameId f : PlanFrames(Map(), plan)) frames.push_back(f.value);
    j["frames"] = frames;
    return JsonResponse(j);
  }

  ApiResponse PlanPng(const std::map<std::string, std::string>& params) const {
    PlanMode mode;
    const PlanResult plan = PlanOf(params, &mode);
    const std::vector<FrameId> frames = PlanFrames(Map(), plan);
    // Images only for the panels shown; DrawPlan draws the others gray.
    std::vector<cv::Mat> images(frames.size());
    if (!frames.empty())
      for (std::size_t i : PlanPanels(Map(), plan, 12)) images[i] = LoadFrameImage(Map(), frames[i]);
    return PngResponse(EncodePng(DrawPlan(Map(), plan, images)));
  }

  ApiResponse Query(const std::map<std::string, std::string>& params) const {
    if (!hooks.clip) throw HttpError(400, "queries are unavailable: " + hooks.query_unavailable);
    const std::string* text = Param(params, "text");
    if (text == nullptr || text->empty()) throw HttpError(400, "give text=... (the query)");
    if (text->size() > 1000) throw HttpError(400, "text: at most 1000 bytes");
    int top = 5;
    if (const std::string* t = Param(params, "top")) {
      const std::uint32_t v = ParseId(*t, std::size_t{1} << 32, "top");
      if (v < 1 || v > static_cast<std::uint32_t>(options.max_query_top))
        throw HttpError(400, fmt::format("top must be in [1, {}]", options.max_query_top));
      top = static_cast<int>(v);
    }
    QueryRequest request;
    request.text = *text;
    request.top = top;
    const MapClip& clip = *hooks.clip;
    QueryAnswer answer;
    {
      std::lock_guard<std::mutex> lock(query_mutex);
      answer = AnswerQuery(Map(), *clip.encoder, clip.stuff.empty() ? nullptr : &clip.stuff, request,
                           clip.index.get());
    }
    answer.map = hooks.query_map;
    answer.clip_model = clip.model_dir;
    return JsonResponse(report::QueryJson(Map(), answer));
  }

  ApiResponse Localize(const std::string& body) const {
    if (Map().descriptors.cols() == 0 || Map().NumFrames() == 0)
      throw HttpError(400, "this map has no descriptors to localize against");
    if (body.size() > options.max_upload_bytes)
      throw HttpError(413, fmt::format("upload of {} bytes is over the limit of {} bytes", body.size(),
                                       options.max_upload_bytes));
    if (body.empty()) throw HttpError(400, "POST the image (JPEG, PNG or WebP) as the request body");
    cv::Mat image;
    try {
      image = DecodeImage(std::vector<std::uint8_t>(body.begin(), body.end()), "upload", options.max_upload_pixels);
    } catch (const Error& e) {
      throw HttpError(400, e.what());
    }
    const Frame& f0 = Map().frames[0];
    try {
      RequireMapSize(build, image.size(), {f0.width, f0.height}, "upload",
                     "crop it to the map's aspect ratio, or map with this camera");
    } catch (const Error& e) {
      throw HttpError(400, e.what());
    }
    std::call_once(localizer_once, [&] {
      localizer = std::make_unique<Localizer>(Map(), LocalizerOptionsForMap(build, LocalizerOptions{}),
                                              hooks.map_path, [](const std::string& w) {
                                                std::fprintf(stderr, "robohop: warning: %s\n", w.c_str());
                                              });
    });
    FrameObservation obs;
    {
      std::lock_guard<std::mutex> lock(processor_mutex);
      if (!processor) processor = std::make_unique<FrameProcessor>(build);
      obs = processor->ProcessImage(image, "upload", {f0.width, f0.height});
    }
    obs.image.release();
    const auto results = localizer->Localize({obs});
    Json j = report::LocalizationJson(results.at(0));  // as localize --json (with the session it localized in)
    j["width"] = image.cols;
    j["height"] = image.rows;
    return JsonResponse(j);
  }

  void LoadReplay(const std::string& dir) {
    std::error_code ec;
    Require(fs::is_directory(dir, ec), dir + ": not a folder (--replay takes a `navigate --record` folder)");
    const std::regex frame_name("frame_([0-9]{5,9})\\.png");
    std::vector<std::pair<long, fs::path>> found;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      std::smatch m;
      const std::string fname = e.path().filename().string();
      if (e.is_regular_file() && std::regex_match(fname, m, frame_name)) found.push_back({std::stol(m[1]), e.path()});
    }
    Require(!ec, dir + ": cannot list: " + ec.message());
    std::sort(found.begin(), found.end());
    for (auto& [step, path] : found) replay_frames.push_back(path);
    if (fs::is_regular_file(fs::path(dir) / "topdown.png", ec)) replay_topdown = fs::path(dir) / "topdown.png";
    const fs::path run = fs::path(dir) / "run.json";
    if (fs::is_regular_file(run, ec)) {
      try {
        replay_run = Json::parse(ReadSmallFile(run, std::size_t{64} << 20));
      } catch (const Json::exception& e) {
        throw Error(run.string() + ": not JSON: " + e.what());
      }
    }
    Require(!replay_frames.empty() || !replay_run.is_null(),
            dir + ": no frame_NNNNN.png or run.json (written by `robohop navigate ... --record DIR`)");
  }

  ApiResponse Replay() const {
    Json j = {{"steps", replay_frames.size()}, {"topdown", !replay_topdown.empty()}};
    j["commands"] = replay_run.is_object() && replay_run.contains("commands") ? replay_run["commands"] : Json::array();
    for (const char* key : {"goal_node", "mode", "final_state", "reason", "frames", "collisions"})
      if (replay_run.is_object() && replay_run.contains(key)) j[key] = replay_run[key];
    return JsonResponse(j);
  }

  ApiResponse ReplayFrame(const std::string& name) const {
    fs::path path;
    if (name == "topdown.png" && !replay_topdown.empty()) {
      path = replay_topdown;
    } else {
      if (name.size() < 5 || name.substr(name.size() - 4) != ".png")
        throw HttpError(404, "replay frames are /api/replay/K.png");
      path = replay_frames.at(ParseId(name.substr(0, name.size() - 4), replay_frames.size(), "replay step"));
    }
    const std::string bytes = ReadSmallFile(path, std::size_t{256} << 20);
    if (bytes.size() < 8 || bytes.compare(0, 4, "\x89PNG") != 0) throw Error(path.string() + ": not a PNG");
    return {200, "image/png", bytes};
  }

  ApiResponse Route(const std::string& method, const std::string& path,
                    const std::map<std::string, std::string>& params, const std::string& body) const {
    if (path.empty() || path[0] != '/') throw HttpError(400, "malformed path");
    const bool get = method == "GET" || method == "HEAD";
    if (const WebAsset* asset = FindWebAsset(path)) {
      if (!get) throw HttpError(405, "use GET");
      return {200, asset->content_type, std::string(reinterpret_cast<const char*>(asset->data), asset->size)};
    }
    const std::vector<std::string> p = SplitPath(path);
    if (p.size() < 2 || p[0] != "api") throw HttpError(404, "no such page or endpoint");
    const std::string& what = p[1];
    if (what == "localize" && p.size() == 2) {
      if (method != "POST") throw HttpError(405, "POST the image to /api/localize");
      return Localize(body);
    }
    if (!get) throw HttpError(405, "use GET");
    if (what == "info" && p.size() == 2) return Info();
    if (what == "session_links" && p.size() == 2) return SessionLinks();
    if (what == "plan" && p.size() == 2) return Plan(params);
    if (what == "plan.png" && p.size() == 2) return PlanPng(params);
    if (what == "query" && p.size() == 2) return Query(params);
    if (what == "replay" && p.size() == 2) return Replay();
    if (what == "replay" && p.size() == 3) return ReplayFrame(p[2]);
    if (what == "frames" && (p.size() == 3 || p.size() == 4)) {
      const FrameId f(ParseId(p[2], Map().NumFrames(), "frame"));
      if (p.size() == 3) return FrameJson(f);
      if (p[3] == "image.png")
        return PngResponse(*CachedPng(f, 0, [&] { return EncodePng(LoadFrameImage(Map(), f)); }));
      if (p[3] == "labels.png") return PngResponse(*CachedPng(f, 1, [&] { return LabelsPng(f); }));
      if (p[3] == "figure.png") return PngResponse(EncodePng(DrawFrame(Map(), f, LoadFrameImage(Map(), f))));
    }
    throw HttpError(404, "no such endpoint");
  }
};

ViewerApi::ViewerApi(std::shared_ptr<const TopologicalMap> map, std::string map_name, const ViewerOptions& options,
                     ViewerHooks hooks)
    : impl_(std::make_unique<Impl>()) {
  RequireValid(options, "viewer");
  Require(map != nullptr, "viewer: no map");
  map->Validate();
  impl_->map = std::move(map);
  impl_->name = std::move(map_name);
  impl_->options = options;
  impl_->hooks = std::move(hooks);
  const TopologicalMap& m = *impl_->map;
  impl_->build = BuildOptionsOf(m);
  impl_->intra.resize(m.NumNodes());
  impl_->inter.resize(m.NumNodes());
  for (const Edge& e : m.edges) {
    if (e.type == EdgeType::kIntra) {
      impl_->intra[e.source.value].push_back({e.target.value, e.similarity});
      impl_->intra[e.target.value].push_back({e.source.value, e.similarity});
      continue;
    }
    impl_->inter[e.source.value].push_back({e.target.value, e.similarity, e.type});
    impl_->inter[e.target.value].push_back({e.source.value, e.similarity, e.type});
    if (e.type == EdgeType::kCrossSession) {
      const std::uint32_t fa = m.nodes[e.source.value].frame.value, fb = m.nodes[e.target.value].frame.value;
      auto& link = impl_->session_links[{std::min(fa, fb), std::max(fa, fb)}];
      link.first += 1;
      link.second = link.first == 1 ? e.similarity : std::max(link.second, e.similarity);
    }
  }
  if (!impl_->hooks.replay_dir.empty()) impl_->LoadReplay(impl_->hooks.replay_dir);
}

ViewerApi::~ViewerApi() = default;

const ViewerOptions& ViewerApi::options() const { return impl_->options; }

ApiResponse ViewerApi::Handle(const std::string& method, const std::string& path,
                              const std::map<std::string, std::string>& params, const std::string& body) const {
  try {
    return impl_->Route(method, path, params, body);
  } catch (const HttpError& e) {
    return ErrorResponse(e.status, e.what());
  } catch (const Error& e) {
    return ErrorResponse(400, e.what());
  } catch (const std::exception& e) {
    return ErrorResponse(500, std::string("internal error: ") + e.what());
  } catch (...) {
    return ErrorResponse(500, "internal error");
  }
}

}  // namespace robohop::server
