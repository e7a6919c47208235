#include "robohop/sessions/stale.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "robohop/core/error.h"
#include "robohop/localization/alignment.h"

namespace robohop::sessions {

bool StaleOptions::IsValid(std::string* error) const { return fields::CheckRanges(*this, error); }

StaleReport MarkStale(TopologicalMap& map, std::uint32_t session, std::span<const FramePairLink> pairs,
                      const StaleOptions& options) {
  RequireValid(options, "stale options");
  Require(session < map.NumSessions(), "stale marks: session " + std::to_string(session) + " of a map of " +
                                           std::to_string(map.NumSessions()) + " sessions");
  StaleReport report;
  const std::size_t n = map.NumNodes();
  auto session_of = [&](NodeId node) { return map.frames[map.nodes[node.value].frame.value].session; };
  // The nodes of the earlier sessions come first (sessions are contiguous, in order).
  const std::uint32_t end_old = map.SessionNodes(session).first.value;
  // Per older node: re-observed by `session`, and the newest earlier session
  // it is linked to.
  std::vector<bool> seen_now(n, false);
  std::vector<std::uint32_t> last_seen(n, 0);
  for (std::uint32_t i = 0; i < end_old; ++i) last_seen[i] = session_of(NodeId(i));
  // The cross-session edges of each verified pair's frames: (a frame, b frame) -> shifts.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<double>> shifts;
  for (const Edge& e : map.edges) {
    if (e.type != EdgeType::kCrossSession) continue;
    const NodeId older = e.source, newer = e.target;  // canonical: source < target, sessions contiguous
    const std::uint32_t so = session_of(older), sn = session_of(newer);
    if (sn == session && so < session) {
      seen_now[older.value] = true;
      shifts[{map.nodes[older.value].frame.value, map.nodes[newer.value].frame.value}].push_back(
          NormalizedOffset(map, newer) - NormalizedOffset(map, older));
    } else if (sn < session) {
      last_seen[older.value] = std::max(last_seen[older.value], sn);
    }
  }
  // Stuff: larger than max_area_fraction of its frame (never marked).
  auto stuff = [&](std::uint32_t i) {
    const Frame& frame = map.frames[map.nodes[i].frame.value];
    return static_cast<double>(map.segments[i].area) / std::max(1, frame.width * frame.height) >
           options.max_area_fraction;
  };
  // Per older node: the verified pairs it was in view in, and of those the
  // pairs whose newer frame shows a node like it near where it is carried.
  std::vector<int> in_view(end_old, 0), like_seen(end_old, 0);
  const bool soft = options.reobserved_similarity < 1 &&
                    map.descriptors.rows() == static_cast<Eigen::Index>(map.NumNodes());
  std::vector<bool> frame_counted(map.NumFrames(), false);
  for (const FramePairLink& p : pairs) {
    if (!p.verified || p.a.value >= map.NumFrames() || p.b.value >= map.NumFrames()) continue;
    if (map.frames[p.b.value].session != session || map.frames[p.a.value].session >= session) continue;
    auto it = shifts.find({p.a.value, p.b.value});
    if (it == shifts.end()) continue;  // no edge in the map: nothing to carry the place by
    ++report.pairs;
    std::vector<double>& s = it->second;
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2), s.end());
    const double shift = s[s.size() / 2];
    const auto [first, last] = map.FrameNodes(p.a);
    const auto [first_b, last_b] = map.FrameNodes(p.b);
    for (std::uint32_t i = first.value; i < last.value; ++i) {
      if (stuff(i)) continue;
      const double carried = NormalizedOffset(map, NodeId(i)) + shift;
      if (std::abs(carried) > 1.0 - options.margin) continue;
      ++in_view[i];
      if (!soft || seen_now[i]) continue;
      for (std::uint32_t j = first_b.value; j < last_b.value; ++j)
        if (std::abs(NormalizedOffset(map, NodeId(j)) - carried) <= options.reobserved_offset &&
            map.descriptors.row(i).dot(map.descriptors.row(j)) >= options.reobserved_similarity) {
          ++like_seen[i];
          break;
        }
    }
  }
  std::vector<StaleNode> before = map.stale_nodes;
  std::sort(before.begin(), before.end(), [](const StaleNode& a, const StaleNode& b) { return a.node < b.node; });
  std::vector<StaleNode> marks;
  marks.reserve(before.size());
  for (const StaleNode& m : before) {  // back when re-observed now
    if (m.node.value < end_old && seen_now[m.node.value]) {
      ++report.cleared;
      continue;
    }
    marks.push_back(m);
  }
  std::vector<StaleNode> added;
  for (std::uint32_t i = 0; i < end_old; ++i) {
    if (in_view[i] < options.min_verified_pairs) continue;
    const std::uint32_t f = map.nodes[i].frame.value;
    if (!frame_counted[f]) frame_counted[f] = true, ++report.frames;
    ++report.nodes_in_view;
    if (seen_now[i]) continue;
    if (like_seen[i] > 0) {  // something like it where it was: segmented or described otherwise, not gone
      ++report.like_seen;
      continue;
    }
    added.push_back(StaleNode{NodeId(i), last_seen[i], session});
  }
  report.marked = added.size();
  // Merge by node: a node marked before takes the newer mark.
  std::vector<StaleNode> out;
  out.reserve(marks.size() + added.size());
  std::size_t x = 0, y = 0;
  while (x < marks.size() || y < added.size()) {
    if (y == added.size() || (x < marks.size() && marks[x].node < added[y].node)) {
      out.push_back(marks[x++]);
    } else {
      if (x < marks.size() && marks[x].node == added[y].node) ++x;
      out.push_back(added[y++]);
    }
  }
  map.stale_nodes = std::move(out);
  return report;
}

}  // namespace robohop::sessions
