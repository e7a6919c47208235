#include "robohop/sessions/shards.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <system_error>

#include <fmt/format.h>

#include "robohop/core/error.h"
#include "robohop/graph/edges.h"
#include "robohop/storage/map_store.h"

namespace robohop::sessions {
namespace fs = std::filesystem;

std::vector<std::string> ListShardFiles(const std::vector<std::string>& inputs) {
  Require(!inputs.empty(), "--shards: give the shard folders or files");
  std::vector<std::string> out;
  for (const std::string& in : inputs) {
    std::error_code ec;
    const fs::file_status status = fs::status(in, ec);
    Require(fs::exists(status), "--shards " + in + ": no such file or folder");
    if (!fs::is_directory(status)) {
      out.push_back(in);
      continue;
    }
    std::vector<std::string> found;
    for (fs::directory_iterator it(in, ec), end; !ec && it != end; it.increment(ec))
      if (ParseShardFileName(it->path().filename().string())) found.push_back(it->path().string());
    Require(!ec, "--shards " + in + ": cannot list the folder: " + ec.message());
    Require(!found.empty(), "--shards " + in + ": the folder holds no shard file (shard-KKKKK-of-NNNNN.db, "
                                               "written by robohop map --shard K/N -o " + in + ")");
    std::sort(found.begin(), found.end());
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

void ShardCheck::Add(const TopologicalMap& graph, const std::string& path) {
  const std::optional<ShardRecord> record = ShardRecordOf(graph, path);
  Require(record.has_value(), path + " is not a shard file (its build options have no shard record; shards are "
                                     "written by robohop map --shard K/N)");
  Require(graph.NumSessions() == 1, fmt::format("{} holds {} sessions; a shard holds one", path, graph.NumSessions()));
  for (const Edge& e : graph.edges)
    Require(e.type != EdgeType::kCrossSession, path + " holds cross-session edges; a shard holds one session");
  seen_.push_back({path, *record, graph.descriptor_name});
  nodes_ += graph.NumNodes();
}

namespace {
std::string BuildKey(const ShardRecord& r) {
  return fmt::format("{}\n{}\n{}\n{}", r.spec.count, r.images, r.image_list_checksum, r.options_json);
}
}  // namespace

std::vector<std::string> ShardCheck::Order() const {
  Require(!seen_.empty(), "no shard files");
  // The build most files share (ties: the first file's).
  std::map<std::string, std::size_t> votes;
  for (const Seen& s : seen_) ++votes[BuildKey(s.record)];
  const Seen* model = &seen_.front();
  for (const Seen& s : seen_)
    if (votes[BuildKey(s.record)] > votes[BuildKey(model->record)]) model = &s;
  std::string foreign;
  for (const Seen& s : seen_) {
    const std::string difference = model->record.BuildDifference(s.record);
    if (!difference.empty())
      foreign += fmt::format("{}{} is a shard of another build than {} ({})", foreign.empty() ? "" : "; ", s.path,
                             model->path, difference);
  }
  Require(foreign.empty(), foreign + "; the shards of one build share their options, image list and N");
  const std::uint32_t n = model->record.spec.count;
  std::vector<const Seen*> by_index(n, nullptr);
  for (const Seen& s : seen_) {
    const Seen*& slot = by_index[s.record.spec.index];
    Require(slot == nullptr, fmt::format("shard {} is given twice: {} and {}", ShardText(s.record.spec), slot ? slot->path : "",
                                         s.path));
    slot = &s;
  }
  std::string missing;
  std::size_t count = 0;
  for (std::uint32_t k = 0; k < n; ++k)
    if (by_index[k] == nullptr) {
      ++count;
      if (count <= 20) missing += fmt::format("{}{} ({})", missing.empty() ? "" : ", ", k, ShardFileName({k, n}));
    }
  if (count > 20) missing += fmt::format(" and {} more", count - 20);
  Require(count == 0, fmt::format("{} of the {} shards of this build {} missing: {} (the shards given: {} in {})", count,
                                  n, count == 1 ? "is" : "are", missing, seen_.size(),
                                  fs::path(model->path).parent_path().string()));
  for (const Seen* s : by_index)
    Require(s->descriptor_name == by_index[0]->descriptor_name,
            fmt::format("{} has descriptors '{}' but {} has '{}'", s->path, s->descriptor_name, by_index[0]->path,
                        by_index[0]->descriptor_name));
  std::vector<std::string> out;
  for (const Seen* s : by_index) out.push_back(s->path);
  build_ = by_index[0]->record;
  return out;
}

const ShardRecord& ShardCheck::Build() const {
  Order();
  return build_;
}

namespace {

// A small map of `frames` of `map` (in the order given: descriptors,
// keypoints, one session) for BuildInterEdges, and the id in `map` of each
// of its nodes.
struct SubMap {
  TopologicalMap map;
  std::vector<std::uint32_t> global_node;
};

SubMap MakeSubMap(const TopologicalMap& map, const std::vector<std::uint32_t>& offsets,
                  const std::vector<std::size_t>& frames) {
  SubMap out;
  std::size_t nodes = 0;
  for (const std::size_t f : frames) nodes += offsets[f + 1] - offsets[f];
  out.map.descriptors = Matrix(static_cast<Eigen::Index>(nodes), map.descriptors.cols());
  out.global_node.reserve(nodes);
  const bool keypoints = map.keypoints.size() >= map.NumFrames() && !map.keypoints.empty();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::size_t f = frames[i];
    Frame frame = map.frames[f];
    frame.id = FrameId(static_cast<std::uint32_t>(i));
    frame.session = 0;
    out.map.frames.push_back(frame);
    const Eigen::Index first_row = static_cast<Eigen::Index>(out.global_node.size());
    const Eigen::Index rows = offsets[f + 1] - offsets[f];
    if (rows > 0) out.map.descriptors.middleRows(first_row, rows) = map.descriptors.middleRows(offsets[f], rows);
    for (std::uint32_t g = offsets[f]; g < offsets[f + 1]; ++g) {
      Node n = map.nodes[g];
      n.id = NodeId(static_cast<std::uint32_t>(out.global_node.size()));
      n.frame = frame.id;
      out.map.nodes.push_back(n);
      out.global_node.push_back(g);
    }
    if (keypoints) out.map.keypoints.push_back(map.keypoints[f]);
  }
  return out;
}

// The edges of `sub`'s inter edges (computed for frames >= first) that
// `keep(source frame, target frame)` (frames of the sub map) accepts, with
// the ids of the map it was cut from.
template <class Keep>
std::vector<Edge> InterEdgesOf(const SubMap& sub, std::size_t first, const GraphOptions& options,
                               const keypoints::KeypointOptions& keypoints, Keep keep) {
  GraphOptions graph = options;
  graph.close_loop = false;
  std::vector<Edge> out;
  for (const Edge& e : BuildInterEdges(sub.map, graph, FrameId(static_cast<std::uint32_t>(first)), keypoints)) {
    if (!keep(sub.map.nodes[e.source.value].frame.value, sub.map.nodes[e.target.value].frame.value)) continue;
    Edge g = MakeEdge(NodeId(sub.global_node[e.source.value]), NodeId(sub.global_node[e.target.value]), e.type,
                      e.similarity, e.inliers);
    out.push_back(g);
  }
  return out;
}

}  // namespace

std::vector<Edge> BoundaryInterEdges(const TopologicalMap& map, std::size_t first_new, const GraphOptions& options,
                                     const keypoints::KeypointOptions& keypoints, std::size_t* pairs) {
  const std::size_t f = map.NumFrames();
  Require(first_new <= f, "BoundaryInterEdges: first_new is past the last frame");
  const std::size_t window = static_cast<std::size_t>(options.inter_window);
  if (first_new == 0 || first_new == f || window == 0) return {};
  // Pairs (t, t') with t < first_new <= t' and t' - t <= window: t' below
  // first_new + window, t from first_new - window.
  const std::size_t begin = first_new > window ? first_new - window : 0;
  const std::size_t end = std::min(f, first_new + window);
  if (pairs)
    for (std::size_t tp = first_new; tp < end; ++tp) *pairs += first_new - std::max(begin, tp >= window ? tp - window : 0);
  std::vector<std::size_t> frames;
  for (std::size_t t = begin; t < end; ++t) frames.push_back(t);
  const SubMap sub = MakeSubMap(map, FrameOffsets(map), frames);
  const std::size_t boundary = first_new - begin;
  return InterEdgesOf(sub, boundary, options, keypoints,
                      [&](std::uint32_t a, std::uint32_t b) { return std::min(a, b) < boundary; });
}

std::vector<Edge> ClosingInterEdges(const TopologicalMap& map, const GraphOptions& options,
                                    const keypoints::KeypointOptions& keypoints, std::size_t* pairs) {
  // BuildInterEdges' closing pairs: for d in [1, W] with F - d > W (else
  // (t, t') is a regular pair), frame t in [F - d, F) to t' = t + d - F.
  // So d <= dmax = min(W, F - W - 1), t among the last dmax frames, t'
  // among the first dmax. In a map of the last dmax frames followed by the
  // first dmax, (t, t') is the regular pair of frames d apart, associated
  // from t to t' as the closing pair is (the fallback when d = 1).
  const std::size_t f = map.NumFrames();
  const std::size_t w = static_cast<std::size_t>(options.inter_window);
  if (f <= w + 1) return {};
  const std::size_t dmax = std::min(w, f - w - 1);
  if (dmax == 0) return {};
  std::vector<std::size_t> frames;
  for (std::size_t t = f - dmax; t < f; ++t) frames.push_back(t);
  for (std::size_t t = 0; t < dmax; ++t) frames.push_back(t);
  const SubMap sub = MakeSubMap(map, FrameOffsets(map), frames);
  if (pairs)
    for (std::size_t d = 1; d <= dmax; ++d) *pairs += d;
  // Keep the pairs from the last block to the first whose distance d in
  // the sub map has F - d > W.
  return InterEdgesOf(sub, dmax, options, keypoints, [&](std::uint32_t a, std::uint32_t b) {
    const std::uint32_t late = std::min(a, b), early = std::max(a, b);
    if (late >= dmax || early < dmax) return false;
    const std::size_t d = early - late;
    return f - d > w;
  });
}

ShardJoiner::ShardJoiner(const ShardRecord& build, std::size_t total_nodes)
    : build_(build), options_(MapBuildOptions::FromJson(build.options_json)), total_nodes_(total_nodes) {
  map_.frames.reserve(static_cast<std::size_t>(build.images));
  map_.nodes.reserve(total_nodes);
  map_.segments.reserve(total_nodes);
}

void ShardJoiner::Add(TopologicalMap shard, const std::string& path) {
  const std::optional<ShardRecord> record = ShardRecordOf(shard, path);
  Require(record.has_value(), path + " is not a shard file (its build options have no shard record)");
  const std::string difference = build_.BuildDifference(*record);
  Require(difference.empty(), path + " is a shard of another build (" + difference + ")");
  Require(next_ < build_.spec.count && record->spec.index == next_,
          fmt::format("{} is shard {}; expected shard {}/{} next", path, ShardText(record->spec), next_,
                      build_.spec.count));
  Require(static_cast<std::size_t>(shard.descriptors.rows()) == shard.NumNodes(),
          path + ": loaded without its descriptors");
  const std::size_t frame_off = map_.frames.size(), node_off = map_.nodes.size();
  Require(frame_off == record->first_frame, fmt::format("{}: its frames start at {}, the shards before it end at {}",
                                                        path, record->first_frame, frame_off));
  const bool with_keypoints = !shard.keypoints.empty();
  if (next_ == 0) {
    map_.descriptor_name = shard.descriptor_name;
    map_.build_options_json = build_.options_json;
    // The nodes announced, else an estimate from this shard (grown below
    // when short, trimmed by Finish).
    if (total_nodes_ == 0) total_nodes_ = shard.NumNodes() * build_.spec.count;
    map_.descriptors = Matrix(static_cast<Eigen::Index>(total_nodes_), shard.descriptors.cols());
    if (shard.clip) map_.clip = Matrix(static_cast<Eigen::Index>(total_nodes_), shard.clip->cols());
    Require(!shard.sessions.empty(), path + ": no session record");
    Session session = shard.sessions.front();
    session.build_options_json = build_.options_json;
    map_.sessions = {session};
  } else {
    Require(shard.descriptor_name == map_.descriptor_name && shard.descriptors.cols() == map_.descriptors.cols(),
            fmt::format("{}: descriptors '{}' of dim {}, the shards before it '{}' of dim {}", path,
                        shard.descriptor_name, shard.descriptors.cols(), map_.descriptor_name, map_.descriptors.cols()));
    Require(shard.clip.has_value() == map_.clip.has_value() &&
                (!shard.clip || shard.clip->cols() == map_.clip->cols()),
            path + ": its CLIP vectors differ from those of the shards before it");
    Require(with_keypoints == !map_.keypoints.empty(), path + (with_keypoints ? ": has keypoints, the shards before it none"
                                                                              : ": has no keypoints, the shards before it have"));
  }
  Require(!with_keypoints || shard.keypoints.size() == shard.NumFrames(), path + ": keypoints missing for some frames");
  if (node_off + shard.NumNodes() > total_nodes_) {  // more than announced or estimated: grow
    total_nodes_ = std::max(node_off + shard.NumNodes(), total_nodes_ + total_nodes_ / 2);
    map_.descriptors.conservativeResize(static_cast<Eigen::Index>(total_nodes_), map_.descriptors.cols());
    if (map_.clip) map_.clip->conservativeResize(static_cast<Eigen::Index>(total_nodes_), map_.clip->cols());
  }
  for (Frame frame : shard.frames) {
    frame.id = FrameId(static_cast<std::uint32_t>(frame.id.value + frame_off));
    frame.session = 0;
    map_.frames.push_back(frame);
  }
  for (Node node : shard.nodes) {
    node.id = NodeId(static_cast<std::uint32_t>(node.id.value + node_off));
    node.frame = FrameId(static_cast<std::uint32_t>(node.frame.value + frame_off));
    map_.nodes.push_back(node);
  }
  for (Segment& s : shard.segments) map_.segments.push_back(std::move(s));
  const auto rows = static_cast<Eigen::Index>(shard.NumNodes());
  if (rows > 0) {
    map_.descriptors.middleRows(static_cast<Eigen::Index>(node_off), rows) = shard.descriptors;
    if (map_.clip) map_.clip->middleRows(static_cast<Eigen::Index>(node_off), rows) = *shard.clip;
  }
  for (FrameKeypoints& k : shard.keypoints) map_.keypoints.push_back(std::move(k));
  const auto offset = static_cast<std::uint32_t>(node_off);
  for (const Edge& e : shard.edges) {
    Require(e.type != EdgeType::kCrossSession, path + " holds cross-session edges; a shard holds one session");
    Edge g = e;
    g.source = NodeId(e.source.value + offset);
    g.target = NodeId(e.target.value + offset);
    (e.type == EdgeType::kIntra ? intra_ : inter_).push_back(g);
  }
  shard = TopologicalMap();  // its memory back before the boundary is computed
  if (frame_off > 0) {
    const std::vector<Edge> boundary =
        BoundaryInterEdges(map_, frame_off, options_.graph, options_.keypoints, &report_.frame_pairs_joined);
    report_.boundary_edges += boundary.size();
    inter_.insert(inter_.end(), boundary.begin(), boundary.end());
  }
  ++next_;
}

TopologicalMap ShardJoiner::Finish(ShardJoinReport* report) {
  Require(next_ == build_.spec.count,
          fmt::format("shard join: {} of the {} shards were added", next_, build_.spec.count));
  if (map_.nodes.size() != total_nodes_) {  // an estimate: trimmed to the nodes
    const auto rows = static_cast<Eigen::Index>(map_.nodes.size());
    map_.descriptors.conservativeResize(rows, map_.descriptors.cols());
    if (map_.clip) map_.clip->conservativeResize(rows, map_.clip->cols());
  }
  if (options_.graph.close_loop) {
    const std::vector<Edge> closing =
        ClosingInterEdges(map_, options_.graph, options_.keypoints, &report_.frame_pairs_joined);
    report_.closing_edges = closing.size();
    inter_.insert(inter_.end(), closing.begin(), closing.end());
  }
  // As a single run stores them: every intra edge (frames in order), then
  // the inter edges, canonical and sorted.
  CanonicalizeEdges(&inter_);
  map_.edges = std::move(intra_);
  map_.edges.insert(map_.edges.end(), inter_.begin(), inter_.end());
  inter_ = {};
  intra_ = {};
  map_.Validate();
  report_.shards = next_;
  report_.frames = map_.NumFrames();
  report_.nodes = map_.NumNodes();
  report_.edges = map_.edges.size();
  if (report) *report = report_;
  return std::move(map_);
}

namespace {

// The files in shard order by their names alone, when the names are
// ShardFileName's of one N, each K once; else empty.
std::vector<std::string> OrderByName(const std::vector<std::string>& files) {
  std::vector<std::string> out;
  for (const std::string& f : files) {
    const std::optional<ShardSpec> spec = ParseShardFileName(fs::path(f).filename().string());
    if (!spec || spec->count != files.size()) return {};
    if (out.empty()) out.resize(files.size());
    if (!out[spec->index].empty()) return {};
    out[spec->index] = f;
  }
  return out;
}

}  // namespace

TopologicalMap JoinShardFiles(const std::vector<std::string>& inputs, ShardJoinReport* report,
                              std::vector<std::string>* ordered_files, const ProgressCallback& progress) {
  const std::vector<std::string> files = ListShardFiles(inputs);
  // The usual case, a folder of one build's shards: each file read once, in
  // the order of its name, checked as it is joined. Anything amiss (a
  // record that is not its name's, another build, ...) falls back to the
  // checks below, which read every file's graph first and name the rule.
  if (const std::vector<std::string> by_name = OrderByName(files); !by_name.empty()) {
    try {
      std::optional<ShardJoiner> joiner;
      for (std::size_t i = 0; i < by_name.size(); ++i) {
        TopologicalMap shard = LoadMap(by_name[i]);
        const std::optional<ShardRecord> record = ShardRecordOf(shard, by_name[i]);
        Require(record.has_value() && record->spec.index == i && record->spec.count == by_name.size() &&
                    shard.NumSessions() == 1,
                by_name[i] + ": not the shard its name says");
        if (!joiner) joiner.emplace(*record, 0);
        joiner->Add(std::move(shard), by_name[i]);
        if (progress && !progress(i + 1, by_name.size())) throw Error("cancelled");
      }
      if (ordered_files) *ordered_files = by_name;
      return joiner->Finish(report);
    } catch (const Error& e) {
      if (std::string(e.what()) == "cancelled") throw;
    }
  }
  ShardCheck check;
  {
    MapParts graph;
    graph.masks = false;
    graph.vectors = false;
    for (const std::string& f : files) check.Add(LoadMap(f, graph), f);
  }
  const std::vector<std::string> ordered = check.Order();
  ShardJoiner joiner(check.Build(), check.Nodes());
  for (std::size_t i = 0; i < ordered.size(); ++i) {
    joiner.Add(LoadMap(ordered[i]), ordered[i]);
    if (progress && !progress(i + 1, ordered.size())) throw Error("cancelled");
  }
  if (ordered_files) *ordered_files = ordered;
  return joiner.Finish(report);
}

}  // namespace robohop::sessions
