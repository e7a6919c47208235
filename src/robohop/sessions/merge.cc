#include "robohop/sessions/merge.h"

#include <algorithm>
#include <map>
#include <utility>

#include "robohop/core/disjoint_sets.h"
#include "robohop/core/error.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/sessions/stale.h"
#include "robohop/storage/map_store.h"

namespace robohop::sessions {

bool MergeOptions::IsValid(std::string* error) const {
  if (!fields::CheckRanges(*this, error)) return false;
  std::string why;
  if (!link.IsValid(&why)) {
    if (error) *error = "link: " + why;
    return false;
  }
  if (!stale.IsValid(&why)) {
    if (error) *error = "stale: " + why;
    return false;
  }
  return true;
}

namespace {

// "the descriptor" of `what` differs: names both files and both values.
[[noreturn]] void Mismatch(const std::string& what, const std::string& label, const std::string& value,
                           const std::string& first_label, const std::string& first_value, const std::string& rule) {
  throw Error("merge: " + label + " has " + what + " " + value + " but " + first_label + " has " + first_value +
              "; " + rule);
}

// "day_left (3f2a...) of A.db", as messages name a session.
std::string SessionLabel(const TopologicalMap& map, std::uint32_t s, const std::string& label) {
  const std::string id = s < map.sessions.size() ? map.sessions[s].id : "";
  const std::string name = s < map.sessions.size() ? map.sessions[s].name : "";
  return (name.empty() ? "session " + std::to_string(s) : name) + (id.empty() ? "" : " (" + id + ")") + " of " +
         label;
}

}  // namespace

SessionSignature SignatureOf(const TopologicalMap& map, std::uint32_t s, const std::string& label) {
  SessionSignature sig;
  const Session* record = s < map.sessions.size() ? &map.sessions[s] : nullptr;
  sig.descriptor_name = record != nullptr && !record->descriptor_name.empty() ? record->descriptor_name
                                                                              : map.descriptor_name;
  sig.descriptor_dim = map.descriptors.cols() > 0 || map.NumNodes() == 0 ? map.descriptors.cols() : 0;
  if (sig.descriptor_dim == 0 && record != nullptr) sig.descriptor_dim = record->descriptor_dim;
  const auto [first, last] = map.SessionFrames(s);
  if (first < last) {
    sig.width = map.frames[first.value].width;
    sig.height = map.frames[first.value].height;
  }
  try {
    sig.segmenter = fields::NameOf(BuildOptionsOf(map, s).segmenter.method);
  } catch (const Error& e) {
    throw Error("merge: " + label + ": " + e.what());
  }
  return sig;
}

void MergeCheck::Add(const TopologicalMap& map, const std::string& label) {
  Require(!map.frames.empty(), "merge: " + label + " has no frames");
  for (std::uint32_t s = 0; s < map.NumSessions(); ++s) {
    const SessionSignature sig = SignatureOf(map, s, label);
    const std::string at = map.NumSessions() > 1 ? label + " (session " + std::to_string(s) + ")" : label;
    if (first_label_.empty()) {
      first_label_ = map.NumSessions() > 1 ? label + " (session 0)" : label;
      first_ = sig;
      continue;
    }
    const SessionSignature& ref = first_;
    if (sig.descriptor_name != ref.descriptor_name)
      Mismatch("descriptor", at, "'" + sig.descriptor_name + "'", first_label_, "'" + ref.descriptor_name + "'",
               "the sessions of one map share the descriptor (build both with the same --describer)");
    if (sig.descriptor_dim != 0 && ref.descriptor_dim != 0 && sig.descriptor_dim != ref.descriptor_dim)
      Mismatch("descriptor dimension", at, std::to_string(sig.descriptor_dim), first_label_,
               std::to_string(ref.descriptor_dim), "the sessions of one map share the descriptor dimension");
    if (sig.width != ref.width || sig.height != ref.height)
      Mismatch("processing size", at, std::to_string(sig.width) + "x" + std::to_string(sig.height), first_label_,
               std::to_string(ref.width) + "x" + std::to_string(ref.height),
               "the sessions of one map share the frame size (build both with the same --width and image aspect)");
    if (sig.segmenter != ref.segmenter)
      Mismatch("segmenter", at, "'" + sig.segmenter + "'", first_label_, "'" + ref.segmenter + "'",
               "the sessions of one map share the segmenter (build both with the same --segmenter)");
  }
  // Session ids: new to the merge, and distinct within the input.
  const std::size_t before = ids_.size();
  for (std::uint32_t s = 0; s < map.NumSessions(); ++s) {
    const Session record = s < map.sessions.size() ? map.sessions[s] : ImplicitSession(map, label);
    const std::string& id = record.id;
    for (std::size_t t = 0; t < ids_.size(); ++t) {
      if (ids_[t].first != id) continue;
      const std::string named = (record.name.empty() ? "session " + std::to_string(s) : record.name) + " (" + id +
                                ") of " + label;
      ids_.resize(before);  // nothing of a refused input is recorded
      throw Error("merge: " + named + (t >= before ? " is in it twice" :
                  " is already in the output (session " + std::to_string(t) + ", from " + ids_[t].second + ")") +
                  "; a session is merged once");
    }
    ids_.emplace_back(id, label);
  }
}

Merger::Merger(const MergeOptions& options, std::size_t expected_nodes)
    : options_(options), expected_nodes_(expected_nodes) {
  RequireValid(options_, "merge: invalid option");
}

std::size_t Merger::FramesToLink() const {
  if (inputs_.size() < 2) return 0;
  return map_.frames.size() - map_.SessionFrames(inputs_[1].first_session).first.value;
}

void Merger::AppendVectors(const TopologicalMap& in) {
  const std::size_t rows = static_cast<std::size_t>(in.descriptors.rows());
  if (map_.descriptors.cols() != in.descriptors.cols() && descriptor_rows_ == 0)
    map_.descriptors.resize(0, in.descriptors.cols());
  if (descriptor_rows_ + rows > static_cast<std::size_t>(map_.descriptors.rows())) {
    const std::size_t want = std::max({descriptor_rows_ + rows, expected_nodes_,
                                       static_cast<std::size_t>(map_.descriptors.rows()) * 3 / 2});
    map_.descriptors.conservativeResize(static_cast<Eigen::Index>(want), in.descriptors.cols());
  }
  if (rows > 0)
    map_.descriptors.middleRows(static_cast<Eigen::Index>(descriptor_rows_), static_cast<Eigen::Index>(rows)) =
        in.descriptors;
  descriptor_rows_ += rows;
  if (!clip_) return;
  const std::size_t crows = static_cast<std::size_t>(in.clip->rows());
  if (clip_rows_ == 0) map_.clip = Matrix(0, in.clip->cols());
  if (clip_rows_ + crows > static_cast<std::size_t>(map_.clip->rows())) {
    const std::size_t want = std::max({clip_rows_ + crows, expected_nodes_,
                                       static_cast<std::size_t>(map_.clip->rows()) * 3 / 2});
    map_.clip->conservativeResize(static_cast<Eigen::Index>(want), in.clip->cols());
  }
  if (crows > 0)
    map_.clip->middleRows(static_cast<Eigen::Index>(clip_rows_), static_cast<Eigen::Index>(crows)) = *in.clip;
  clip_rows_ += crows;
}

void Merger::Add(MergeInput input) {
  TopologicalMap& in = input.map;
  const std::string& label = input.label;
  Require(!finished_, "merge: Add after Finish");
  try {
    in.Validate();
  } catch (const Error& e) {
    throw Error("merge: " + label + ": " + e.what());
  }
  check_.Add(in, label);
  if (in.sessions.empty()) in.sessions.push_back(ImplicitSession(in, label));

  const bool first = inputs_.empty();
  const auto frame_offset = static_cast<std::uint32_t>(map_.frames.size());
  const auto node_offset = static_cast<std::uint32_t>(map_.nodes.size());
  const auto session_offset = static_cast<std::uint32_t>(map_.sessions.size());

  // CLIP vectors and keypoints: kept while every input has them alike.
  const bool has_clip = in.clip.has_value() && in.clip->rows() == static_cast<Eigen::Index>(in.NumNodes());
  clip_seen_ = clip_seen_ || has_clip;
  if (clip_ && (!has_clip || (!first && map_.clip && map_.clip->cols() != in.clip->cols()))) {
    clip_missing_ = !has_clip ? label + " has none"
                              : label + "'s have " + std::to_string(in.clip->cols()) + " dimensions, " +
                                    inputs_[0].label + "'s " + std::to_string(map_.clip->cols());
    clip_ = false;
    map_.clip.reset();
    clip_rows_ = 0;
  }
  auto keypoint_bytes = [](const TopologicalMap& m) {
    for (const FrameKeypoints& k : m.keypoints)
      if (k.descriptor_bytes != 0) return k.descriptor_bytes;
    return 0;
  };
  const bool has_keypoints = in.keypoints.size() == in.frames.size();
  keypoints_seen_ = keypoints_seen_ || has_keypoints;
  if (keypoints_ && (!has_keypoints || (!first && keypoint_bytes(in) != 0 && keypoint_bytes(map_) != 0 &&
                                        keypoint_bytes(in) != keypoint_bytes(map_)))) {
    keypoints_missing_ = !has_keypoints ? label + " has none"
                                        : label + "'s descriptors have " + std::to_string(keypoint_bytes(in)) +
                                              " bytes, " + inputs_[0].label + "'s " +
                                              std::to_string(keypoint_bytes(map_));
    keypoints_ = false;
    map_.keypoints.clear();
    map_.keypoints.shrink_to_fit();
  }

  if (first) {
    map_.descriptor_name = in.descriptor_name;
    map_.build_options_json = in.build_options_json;
    if (expected_nodes_ > 0) {
      map_.nodes.reserve(expected_nodes_);
      map_.segments.reserve(expected_nodes_);
    }
  }
  for (Frame& f : in.frames) {
    f.id = FrameId(f.id.value + frame_offset);
    f.session += session_offset;
    map_.frames.push_back(std::move(f));
  }
  for (Node& n : in.nodes) {
    n.id = NodeId(n.id.value + node_offset);
    n.frame = FrameId(n.frame.value + frame_offset);
    map_.nodes.push_back(n);
  }
  for (Segment& s : in.segments) map_.segments.push_back(std::move(s));
  AppendVectors(in);
  if (keypoints_)
    for (FrameKeypoints& k : in.keypoints) map_.keypoints.push_back(std::move(k));
  // Grown geometrically: reserving the exact size per input copied every
  // edge merged so far at each input (quadratic in the inputs).
  if (map_.edges.size() + in.edges.size() > map_.edges.capacity())
    map_.edges.reserve(std::max(map_.edges.size() + in.edges.size(), 2 * map_.edges.capacity()));
  for (const Edge& e : in.edges) {
    Edge out = e;
    out.source = NodeId(e.source.value + node_offset);
    out.target = NodeId(e.target.value + node_offset);
    map_.edges.push_back(out);
  }
  for (const StaleNode& m : in.stale_nodes)
    map_.stale_nodes.push_back({NodeId(m.node.value + node_offset), m.last_seen_session + session_offset,
                                m.stale_in_session + session_offset});
  for (Session& s : in.sessions) {
    map_.sessions.push_back(std::move(s));
    session_inputs_.push_back(label);
  }
  inputs_.push_back({inputs_.size(), label, session_offset, static_cast<std::uint32_t>(map_.sessions.size()) - session_offset,
                     map_.edges.size()});
  in = TopologicalMap{};  // the input's memory goes now
}

MergeResult Merger::Finish(const ProgressCallback& progress) {
  Require(!inputs_.empty(), "merge: no input maps");
  Require(!finished_, "merge: Finish called twice");
  finished_ = true;
  map_.descriptors.conservativeResize(static_cast<Eigen::Index>(descriptor_rows_), map_.descriptors.cols());
  if (map_.clip) map_.clip->conservativeResize(static_cast<Eigen::Index>(clip_rows_), map_.clip->cols());
  map_.Validate();

  MergeReport report;
  report.inputs = inputs_.size();
  report.sessions_in = map_.sessions.size();
  std::vector<std::size_t> session_input(map_.sessions.size());
  for (const Appended& a : inputs_)
    for (std::uint32_t s = a.first_session; s < a.first_session + a.sessions; ++s) session_input[s] = a.input;

  // Link every appended session to the sessions before it. The links of
  // input j go after its own edges (the order merging the inputs up to j
  // gives), so that merging (A, B) then C writes what merging (A, B, C) does.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> added;
  std::vector<std::vector<Edge>> links(inputs_.size());
  const std::size_t to_link = FramesToLink();
  std::size_t linked = 0;
  auto session_of = [&](NodeId n) { return map_.frames[map_.nodes[n.value].frame.value].session; };
  // Once for every session: the links added below take no part in them.
  const LinkDescriptors descriptors =
      inputs_.size() > 1 ? ComputeLinkDescriptors(map_, options_.link) : LinkDescriptors{};
  for (std::size_t j = 1; j < inputs_.size(); ++j) {
    const Appended& a = inputs_[j];
    for (std::uint32_t s = a.first_session; s < a.first_session + a.sessions; ++s) {
      const auto [f0, f1] = map_.SessionFrames(s);
      const std::size_t frames = f1.value - f0.value;
      const ProgressCallback inner = [&](std::size_t done, std::size_t total) {
        const std::size_t part = total == 0 ? 0 : std::min(frames, done * frames / total);
        return !progress || progress(linked + part, to_link);
      };
      LinkResult result = LinkSession(map_, s, options_.link, descriptors, inner);
      linked += frames;
      if (progress && !progress(linked, to_link)) throw Error("merge: cancelled");
      report.frame_pairs_examined += result.pairs.size();
      const std::size_t before = links[j].size();
      for (const Edge& e : result.edges) {
        const std::uint32_t sa = session_of(e.source), sb = session_of(e.target);
        // Sessions of one input keep the edges the input holds between them.
        if (session_input[sa] == session_input[sb]) continue;
        links[j].push_back(e);
        ++added[{std::min(sa, sb), std::max(sa, sb)}];
      }
      // The next session sees these links, as a merge of the inputs up to
      // this session would have stored them.
      map_.edges.insert(map_.edges.end(), links[j].begin() + static_cast<std::ptrdiff_t>(before), links[j].end());
      // The earlier sessions' nodes this session's verified frames of their
      // place do not re-observe are stale (sessions/stale.h).
      MarkStale(map_, s, result.pairs, options_.stale);
    }
  }
  // Each input's own edges, then its links.
  {
    std::vector<Edge> ordered;
    ordered.reserve(map_.edges.size());
    std::size_t begin = 0;
    for (std::size_t j = 0; j < inputs_.size(); ++j) {
      ordered.insert(ordered.end(), map_.edges.begin() + static_cast<std::ptrdiff_t>(begin),
                     map_.edges.begin() + static_cast<std::ptrdiff_t>(inputs_[j].edges_end));
      ordered.insert(ordered.end(), links[j].begin(), links[j].end());
      begin = inputs_[j].edges_end;
      report.added_cross_session_edges += links[j].size();
    }
    map_.edges = std::move(ordered);
  }
  std::sort(map_.stale_nodes.begin(), map_.stale_nodes.end(),
            [](const StaleNode& x, const StaleNode& y) { return x.node < y.node; });
  map_.Validate();

  // Cross-session edges per pair of sessions.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> pairs;
  for (const Edge& e : map_.edges) {
    if (e.type != EdgeType::kCrossSession) continue;
    const std::uint32_t sa = session_of(e.source), sb = session_of(e.target);
    ++pairs[{std::min(sa, sb), std::max(sa, sb)}];
  }
  for (const auto& [key, n] : pairs) {
    const auto it = added.find(key);
    report.cross_session_edges.push_back({key.first, key.second, n, it == added.end() ? 0 : it->second});
  }

  // Components over all edges (union-find), then the sessions they join.
  const std::size_t num_sessions = map_.sessions.size();
  std::vector<int> parent, size;
  DisjointSets nodes{parent, size};
  nodes.Reset(static_cast<int>(map_.NumNodes()));
  for (const Edge& e : map_.edges) {
    const int ra = nodes.Find(static_cast<int>(e.source.value)), rb = nodes.Find(static_cast<int>(e.target.value));
    if (ra != rb) nodes.Join(ra, rb);
  }
  std::vector<int> sparent, ssize;
  DisjointSets groups{sparent, ssize};
  groups.Reset(static_cast<int>(num_sessions));
  std::vector<int> root_session(map_.NumNodes(), -1);  // per component root: a session it holds
  for (std::size_t i = 0; i < map_.NumNodes(); ++i) {
    const int r = nodes.Find(static_cast<int>(i));
    if (r == static_cast<int>(i)) {
      ++report.components;
      report.largest_component_nodes = std::max(report.largest_component_nodes, static_cast<std::size_t>(size[r]));
    }
    const int s = static_cast<int>(session_of(NodeId(static_cast<std::uint32_t>(i))));
    if (root_session[r] < 0) {
      root_session[r] = s;
    } else {
      const int ga = groups.Find(root_session[r]), gb = groups.Find(s);
      if (ga != gb) groups.Join(ga, gb);
    }
  }
  std::vector<int> group_of_root(num_sessions, -1);
  for (std::uint32_t s = 0; s < num_sessions; ++s) {
    const int r = groups.Find(static_cast<int>(s));
    if (group_of_root[r] < 0) {
      group_of_root[r] = static_cast<int>(report.session_groups.size());
      report.session_groups.emplace_back();
    }
    report.session_groups[group_of_root[r]].push_back(s);
    if (r != groups.Find(0)) report.disconnected_sessions.push_back(s);
  }

  for (std::uint32_t s = 0; s < num_sessions; ++s) {
    const auto [f0, f1] = map_.SessionFrames(s);
    const auto [n0, n1] = map_.SessionNodes(s);
    const Session& rec = map_.sessions[s];
    report.sessions.push_back({s, rec.id, rec.name, session_input[s], session_inputs_[s], f1.value - f0.value,
                               n1.value - n0.value, session_input[s] > 0});
  }
  report.sessions_out = num_sessions;
  report.frames = map_.NumFrames();
  report.nodes = map_.NumNodes();
  report.edges = map_.edges.size();
  if (!clip_ && clip_seen_)
    report.warnings.push_back("CLIP vectors left out of the merged map (text queries need them): " + clip_missing_);
  if (!keypoints_ && keypoints_seen_)
    report.warnings.push_back("keypoints left out of the merged map (linking and localization verify by the "
                              "frames' shift instead): " + keypoints_missing_);

  if (options_.require_connected && !report.Connected()) {
    std::string list;
    for (const std::uint32_t s : report.disconnected_sessions)
      list += (list.empty() ? "" : ", ") + SessionLabel(map_, s, session_inputs_[s]);
    throw Error("merge: sessions " + list + " are joined to " + SessionLabel(map_, 0, session_inputs_[0]) +
                " by no cross-session edge, and the merge was to leave every session connected; nothing was written");
  }
  return {std::move(map_), std::move(report)};
}

MergeResult MergeMaps(std::vector<MergeInput> inputs, const MergeOptions& options, const ProgressCallback& progress) {
  Require(!inputs.empty(), "merge: no input maps");
  std::size_t nodes = 0;
  for (const MergeInput& in : inputs) nodes += in.map.NumNodes();
  Merger merger(options, nodes);
  // Every input checked against the first before any is linked.
  MergeCheck check;
  for (const MergeInput& in : inputs) check.Add(in.map, in.label);
  for (MergeInput& in : inputs) merger.Add(std::move(in));
  return merger.Finish(progress);
}

}  // namespace robohop::sessions
