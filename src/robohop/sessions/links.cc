#include "robohop/sessions/links.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <set>
#include <thread>
#include <utility>

#include "robohop/core/error.h"
#include "robohop/graph/aggregation.h"
#include "robohop/graph/dot_kernel.h"
#include "robohop/graph/edges.h"
#include "robohop/keypoints/keypoints.h"
#include "robohop/localization/index.h"
#include "robohop/localization/localizer.h"
#include "robohop/localization/retrieval.h"
#include "robohop/localization/verification.h"
#include "robohop/mapping/map_builder.h"

namespace robohop::sessions {

bool LinkOptions::IsValid(std::string* error) const { return fields::CheckRanges(*this, error); }

namespace {

// The default match_threshold lies this far below Eq. 1's (LinkOptions).
constexpr float kLinkThresholdBelowEq1 = 0.02f;

// "session 1 ('day_right')" as messages name a session.
std::string SessionName(const TopologicalMap& map, std::uint32_t s) {
  std::string out = "session " + std::to_string(s);
  if (s < map.sessions.size() && !map.sessions[s].name.empty()) out += " ('" + map.sessions[s].name + "')";
  return out;
}

// What one frame of the linked session gave.
struct FrameLinks {
  std::vector<FramePairLink> pairs;
  std::vector<Edge> edges;
};

struct Context {
  const TopologicalMap& map;
  const LinkOptions& options;
  const Matrix& match_h;                 // normalized rows, NumNodes
  std::vector<bool> keypoints;           // per session: holds keypoints usable with the linked session's
  keypoints::KeypointOptions kp;         // the linked session's, min_inliers = options.min_inliers
  float match_threshold = 0.f;
};

bool UseKeypoints(const Context& c, std::uint32_t earlier, std::uint32_t linked) {
  if (c.options.verification == LinkVerification::kShift) return false;
  return c.keypoints[earlier] && c.keypoints[linked];
}

// Segment matching and verification of one candidate pair (a earlier, b linked).
void LinkPair(const Context& c, FramePairLink& pair, std::vector<Edge>& edges) {
  const TopologicalMap& map = c.map;
  std::vector<NodePairMatch> matches = MatchFrameNodes(map, c.match_h, pair.a, pair.b, c.match_threshold);
  pair.matches = static_cast<std::uint32_t>(matches.size());
  std::vector<std::size_t> kept;
  const std::uint32_t sa = map.frames[pair.a.value].session, sb = map.frames[pair.b.value].session;
  if (UseKeypoints(c, sa, sb)) {
    pair.keypoints = true;
    const FrameKeypoints& ka = map.keypoints[pair.a.value];
    const FrameKeypoints& kb = map.keypoints[pair.b.value];
    const keypoints::FrameMatches m = keypoints::MatchFrames(ka, kb, c.kp);
    pair.inliers = static_cast<std::uint32_t>(m.matches.size());
    if (pair.inliers < static_cast<std::uint32_t>(c.options.min_inliers)) return;
    const std::uint32_t first_a = map.FrameNodes(pair.a).first.value, first_b = map.FrameNodes(pair.b).first.value;
    if (c.options.keypoint_edges == KeypointEdges::kShift) {
      std::vector<double> shifts;
      for (const NodePairMatch& x : matches) shifts.push_back(x.shift);
      ShiftConsensus(shifts, c.options.shift_tolerance, &kept);
    } else {
      const std::vector<keypoints::SegmentLink> links = keypoints::LinkSegments(ka, kb, m, c.kp);
      if (c.options.keypoint_edges == KeypointEdges::kLinks) {
        matches.clear();
        for (const keypoints::SegmentLink& l : links) {
          const NodeId from(first_a + static_cast<std::uint32_t>(l.a)), to(first_b + static_cast<std::uint32_t>(l.b));
          matches.push_back({from, to, c.match_h.row(from.value).dot(c.match_h.row(to.value)),
                             NormalizedOffset(map, to) - NormalizedOffset(map, from)});
          kept.push_back(matches.size() - 1);
        }
      } else {
        std::set<std::pair<int, int>> linked;
        for (const keypoints::SegmentLink& l : links) linked.emplace(l.a, l.b);
        for (std::size_t i = 0; i < matches.size(); ++i)
          if (linked.count({static_cast<int>(matches[i].from.value - first_a),
                            static_cast<int>(matches[i].to.value - first_b)}))
            kept.push_back(i);
      }
    }
  } else {
    std::vector<double> shifts;
    for (const NodePairMatch& m : matches) shifts.push_back(m.shift);
    const FrameAlignment a = ShiftConsensus(shifts, c.options.shift_tolerance, &kept);
    pair.inliers = static_cast<std::uint32_t>(a.matches);
    if (a.matches < c.options.min_matches) kept.clear();
  }
  if (kept.empty()) return;
  pair.verified = true;
  double sum = 0;
  for (std::size_t i : kept) {
    const NodePairMatch& m = matches[i];
    const float similarity = map.descriptors.row(m.from.value).dot(map.descriptors.row(m.to.value));
    sum += similarity;
    edges.push_back(MakeEdge(m.from, m.to, EdgeType::kCrossSession, similarity, pair.inliers));
  }
  pair.edges = static_cast<std::uint32_t>(kept.size());
  pair.score = static_cast<float>(sum / static_cast<double>(kept.size()));
}

}  // namespace

LinkDescriptors ComputeLinkDescriptors(const TopologicalMap& map, const LinkOptions& options) {
  RequireValid(options, "link options");
  // Eq. 2 over each session's own edges (AggregateLayers leaves the
  // cross-session ones out), rows normalized as the Localizer's.
  LinkDescriptors d;
  const int top = std::max(options.layers, options.match_layers);
  if (top > 0) d.layers = AggregateLayers(map.descriptors, map.edges, top);
  for (Matrix& m : d.layers) NormalizeRows(m);
  if (options.prefilter_frames > 0) {
    // Frame descriptors: the normalized mean of the frame's voting rows.
    const Matrix& vote = d.Layer(map, options.layers);
    d.frames = Matrix::Zero(static_cast<Eigen::Index>(map.NumFrames()), vote.cols());
    for (const Node& n : map.nodes) d.frames.row(n.frame.value) += vote.row(n.id.value);
    NormalizeRows(d.frames);
  }
  return d;
}

LinkResult LinkSession(const TopologicalMap& map, std::uint32_t session, const LinkOptions& options,
                       const ProgressCallback& progress) {
  return LinkSession(map, session, options, ComputeLinkDescriptors(map, options), progress);
}

LinkResult LinkSession(const TopologicalMap& map, std::uint32_t session, const LinkOptions& options,
                       const LinkDescriptors& descriptors, const ProgressCallback& progress) {
  RequireValid(options, "link options");
  Require(session < map.NumSessions(), "link: session " + std::to_string(session) + " is out of range (the map has " +
                                           std::to_string(map.NumSessions()) + " sessions)");
  Require(map.descriptors.rows() == static_cast<Eigen::Index>(map.NumNodes()),
          "link: the map's descriptors have " + std::to_string(map.descriptors.rows()) + " rows for " +
              std::to_string(map.NumNodes()) + " nodes");
  LinkResult result;
  // Named pair members, not structured bindings: the workers' lambda below
  // captures them, which clang 14 (the sanitizer build) refuses for bindings.
  const auto session_frames = map.SessionFrames(session);
  const auto session_nodes = map.SessionNodes(session);
  const FrameId first_frame = session_frames.first, end_frame = session_frames.second;
  const NodeId first_node = session_nodes.first, end_node = session_nodes.second;
  result.frames = end_frame.value - first_frame.value;
  if (session == 0 || result.frames == 0 || first_node.value == 0) return result;

  // The sessions must hold one kind of descriptor (a merge refuses others;
  // a map put together by hand may not have).
  const Session* linked_record = session < map.sessions.size() ? &map.sessions[session] : nullptr;
  for (std::uint32_t s = 0; s < session && linked_record; ++s) {
    const Session& r = map.sessions[s];
    Require(r.descriptor_name.empty() || linked_record->descriptor_name.empty() ||
                r.descriptor_name == linked_record->descriptor_name,
            "link: " + SessionName(map, s) + " has descriptor '" + r.descriptor_name + "' but " +
                SessionName(map, session) + " has '" + linked_record->descriptor_name + "'");
    Require(r.descriptor_dim == 0 || linked_record->descriptor_dim == 0 ||
                r.descriptor_dim == linked_record->descriptor_dim,
            "link: " + SessionName(map, s) + " has " + std::to_string(r.descriptor_dim) + "-dim descriptors but " +
                SessionName(map, session) + " has " + std::to_string(linked_record->descriptor_dim) + "-dim");
  }

  const MapBuildOptions build = BuildOptionsOf(map, session);
  const float vote_threshold = options.vote_threshold ? static_cast<float>(*options.vote_threshold)
                                                      : DefaultMatchThreshold(build.describer.method);

  const int top = std::max(options.layers, options.match_layers);
  Require(descriptors.layers.size() == static_cast<std::size_t>(top) &&
              (top == 0 || descriptors.layers.back().rows() == map.descriptors.rows()),
          "link: the link descriptors are not this map's (ComputeLinkDescriptors)");
  const Matrix& vote_h = descriptors.Layer(map, options.layers);
  const bool prefilter = options.prefilter_frames > 0;
  Require(!prefilter || (descriptors.frames.rows() == static_cast<Eigen::Index>(map.NumFrames()) &&
                         descriptors.frames.cols() == vote_h.cols()),
          "link: the link descriptors hold no frame descriptors of this map (ComputeLinkDescriptors with "
          "prefilter_frames)");

  Context c{map, options, descriptors.Layer(map, options.match_layers), {}, build.keypoints, 0.f};
  c.kp.min_inliers = options.min_inliers;
  c.match_threshold = options.match_threshold ? static_cast<float>(*options.match_threshold)
                                              : DefaultInterThreshold(build.describer.method) - kLinkThresholdBelowEq1;
  c.keypoints.assign(session + 1, false);
  const bool map_keypoints = map.keypoints.size() == map.NumFrames();
  for (std::uint32_t s = 0; s <= session; ++s) {
    const keypoints::KeypointOptions k = BuildOptionsOf(map, s).keypoints;
    c.keypoints[s] = map_keypoints && k.enabled() && k.method == build.keypoints.method;
    if (options.verification == LinkVerification::kKeypoints)
      Require(c.keypoints[s], "link: verification keypoints needs keypoints of one method in every session, but " +
                                  SessionName(map, s) +
                                  (map_keypoints && k.enabled() ? " holds another method's than " + SessionName(map, session)
                                                                : std::string(" holds none")) +
                                  " (build the maps with the same --keypoints, or use verification shift)");
  }

  // Retrieval's first stage: the session's frames against the earlier
  // frames (prefilter), else every node of the session against every
  // earlier node, once.
  std::vector<RetrievalHit> hits;
  std::vector<std::vector<int>> near;
  if (prefilter) {
    // The retrieval index of the earlier frames (localization/index.h;
    // exact, RetrieveTopK's very hits, below its auto threshold of frames).
    const localization::RetrievalIndex index =
        localization::RetrievalIndex::Build(descriptors.frames.topRows(first_frame.value), {});
    const auto top = index.Search(descriptors.frames.middleRows(first_frame.value, result.frames),
                                  static_cast<std::size_t>(options.prefilter_frames));
    near.resize(top.size());
    for (std::size_t i = 0; i < top.size(); ++i)
      for (const RetrievalHit& h : top[i]) near[i].push_back(h.index);
  } else {
    const Matrix queries = vote_h.middleRows(first_node.value, end_node.value - first_node.value);
    hits = RetrieveBest(queries, vote_h, 0, first_node.value);
  }

  std::vector<FrameLinks> per_frame(result.frames);
  std::vector<std::exception_ptr> errors(result.frames);
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> cancelled{false};
  std::mutex progress_mutex;
  auto worker = [&] {
    std::vector<RetrievalHit> local;
    Matrix scores;
    for (std::size_t i; (i = next++) < result.frames && !cancelled;) {
      try {
        const FrameId b(first_frame.value + static_cast<std::uint32_t>(i));
        const auto [fb, lb] = map.FrameNodes(b);
        const std::uint32_t nb = lb.value - fb.value;
        if (prefilter) {
          // Each node's best among the nodes of the frame's nearest earlier
          // frames, taken in frame order so ties go to the lower node as
          // RetrieveBest's do (with every earlier frame: its very hits).
          std::vector<int> frames = near[i];
          std::sort(frames.begin(), frames.end());
          local.assign(nb, RetrievalHit{});
          for (const int f : frames) {
            const auto [fa, la] = map.FrameNodes(FrameId(static_cast<std::uint32_t>(f)));
            const std::uint32_t na = la.value - fa.value;
            if (na == 0 || nb == 0) continue;
            scores.resize(nb, na);
            internal::DotProducts(vote_h.row(fb.value).data(), nb, vote_h.row(fa.value).data(), na, vote_h.cols(),
                                  scores.data());
            for (std::uint32_t q = 0; q < nb; ++q) {
              Eigen::Index j;
              const float sim = scores.row(q).maxCoeff(&j);
              if (local[q].index < 0 || sim > local[q].similarity)
                local[q] = {static_cast<int>(fa.value + static_cast<std::uint32_t>(j)), sim};
            }
          }
        }
        std::vector<NodeMatch> votes;
        for (std::uint32_t n = fb.value; n < lb.value; ++n) {
          const RetrievalHit& hit = prefilter ? local[n - fb.value] : hits[n - first_node.value];
          if (hit.index < 0 || hit.similarity <= vote_threshold) continue;
          const NodeId node(static_cast<std::uint32_t>(hit.index));
          votes.push_back({n - fb.value, node, map.nodes[node.value].frame, hit.similarity});
        }
        FrameLinks& out = per_frame[i];
        for (FrameId a : TopVotedFrames(votes, static_cast<std::size_t>(options.candidate_frames))) {
          FramePairLink pair;
          pair.a = a;
          pair.b = b;
          pair.votes = static_cast<std::uint32_t>(
              std::count_if(votes.begin(), votes.end(), [&](const NodeMatch& m) { return m.frame == a; }));
          LinkPair(c, pair, out.edges);
          out.pairs.push_back(pair);
        }
      } catch (...) {
        errors[i] = std::current_exception();
        cancelled = true;
      }
      const std::size_t d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        if (!progress(d, result.frames)) cancelled = true;
      }
    }
  };
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t count =
      std::clamp<std::size_t>(options.threads > 0 ? static_cast<std::size_t>(options.threads) : hw, 1, result.frames);
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < count; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  Require(!cancelled, "linking cancelled");

  for (FrameLinks& f : per_frame) {
    if (!f.edges.empty()) ++result.frames_linked;
    result.pairs.insert(result.pairs.end(), f.pairs.begin(), f.pairs.end());
    result.edges.insert(result.edges.end(), f.edges.begin(), f.edges.end());
  }
  CanonicalizeEdges(&result.edges);
  return result;
}

}  // namespace robohop::sessions
