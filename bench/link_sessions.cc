// Measures the links across sessions (issue 26's acceptance) on two
// frame-aligned traversals, e.g. Gardens Point day_left and day_right: the
// second map is appended to the first as a second session in memory (frames,
// nodes, edges and keypoints renumbered, as a merge does) and linked to it
// by sessions::LinkSession (what `robohop merge` runs per appended session),
// and the cross-session edges are scored:
//  - precision: an edge is right when its two frames' indices in their
//    sessions are within --radius (5) of each other;
//  - linked: the fraction of the second map's frames that at least one edge
//    joins to the first (and, "linked_right", by at least one right edge).
// Reported for all frames of the second map and for its frames before and
// from --split (tune on one part, report the other).
//
//   build/bench/robohop_link_sessions day_left.db day_right.db [--set candidate_frames=5 ...]
//       [--radius 5] [--split 100]
//
// --set takes any declared LinkOptions field (sessions/links.h) by name.
// Prints one JSON object. Not a test: nothing here is timed or asserted.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "robohop/core/error.h"
#include "robohop/core/options_json.h"
#include "robohop/sessions/links.h"
#include "robohop/storage/map_store.h"

using namespace robohop;

namespace {

struct Part {
  std::string name;
  std::uint32_t lo = 0, hi = 0;  // frames [lo, hi) of the second session
};

nlohmann::json Score(const TopologicalMap& map, const Part& part, int radius) {
  const auto [b0, b1] = map.SessionFrames(1);
  const std::uint32_t a0 = map.SessionFrames(0).first.value;
  std::size_t edges = 0, right = 0;
  std::vector<int> linked(part.hi - part.lo, 0), linked_right(part.hi - part.lo, 0);
  for (const Edge& e : map.edges) {
    if (e.type != EdgeType::kCrossSession) continue;
    std::uint32_t fa = map.nodes[e.source.value].frame.value, fb = map.nodes[e.target.value].frame.value;
    if (map.frames[fa].session == 1) std::swap(fa, fb);
    const std::uint32_t ia = fa - a0, ib = fb - b0.value;
    if (ib < part.lo || ib >= part.hi) continue;
    ++edges;
    const bool ok = std::abs(static_cast<int>(ia) - static_cast<int>(ib)) <= radius;
    right += ok;
    linked[ib - part.lo] = 1;
    if (ok) linked_right[ib - part.lo] = 1;
  }
  std::size_t l = 0, lr = 0;
  for (std::size_t i = 0; i < linked.size(); ++i) {
    l += linked[i];
    lr += linked_right[i];
  }
  const double n = static_cast<double>(part.hi - part.lo);
  return {{"part", part.name},
          {"frames", part.hi - part.lo},
          {"edges", edges},
          {"right_edges", right},
          {"precision", edges ? static_cast<double>(right) / edges : 0.0},
          {"frames_linked", l},
          {"linked", n > 0 ? l / n : 0.0},
          {"linked_right", n > 0 ? lr / n : 0.0}};
}

// `b` appended to `a` as its second session: what linking reads of a merge.
TopologicalMap AppendSession(TopologicalMap a, const TopologicalMap& b) {
  const std::uint32_t frames = static_cast<std::uint32_t>(a.NumFrames()), nodes = static_cast<std::uint32_t>(a.NumNodes());
  for (Frame f : b.frames) {
    f.id = FrameId(f.id.value + frames);
    f.session = 1;
    a.frames.push_back(f);
  }
  for (Node n : b.nodes) {
    n.id = NodeId(n.id.value + nodes);
    n.frame = FrameId(n.frame.value + frames);
    a.nodes.push_back(n);
  }
  a.segments.insert(a.segments.end(), b.segments.begin(), b.segments.end());
  Require(a.descriptors.cols() == b.descriptors.cols(), "the two maps' descriptors differ in dimension");
  a.descriptors.conservativeResize(a.descriptors.rows() + b.descriptors.rows(), a.descriptors.cols());
  a.descriptors.bottomRows(b.descriptors.rows()) = b.descriptors;
  a.clip.reset();
  for (Edge e : b.edges) {
    e.source = NodeId(e.source.value + nodes);
    e.target = NodeId(e.target.value + nodes);
    a.edges.push_back(e);
  }
  if (!a.keypoints.empty() && !b.keypoints.empty()) a.keypoints.insert(a.keypoints.end(), b.keypoints.begin(), b.keypoints.end());
  else a.keypoints.clear();
  Require(a.sessions.size() <= 1 && b.sessions.size() <= 1, "each map must be one session");
  Session first = a.sessions.empty() ? Session{} : a.sessions[0], second = b.sessions.empty() ? Session{} : b.sessions[0];
  if (first.id.empty()) first.id = std::string(32, '0');
  if (second.id.empty() || second.id == first.id) second.id = std::string(32, '1');
  if (first.build_options_json.empty()) first.build_options_json = a.build_options_json;
  if (second.build_options_json.empty()) second.build_options_json = b.build_options_json;
  a.sessions = {first, second};
  a.stale_nodes.clear();
  a.Validate();
  return a;
}

int Usage() {
  std::fprintf(stderr,
               "usage: robohop_link_sessions A.db B.db [--set FIELD=VALUE ...] [--radius R] [--split N]\n"
               "FIELD: a LinkOptions field (sessions/links.h):");
  for (const std::string& n : fields::Names<sessions::LinkOptions>()) std::fprintf(stderr, " %s", n.c_str());
  std::fprintf(stderr, "\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> maps;
  sessions::LinkOptions options;
  int radius = 5;
  long split = -1;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if ((arg == "--set" || arg == "--radius" || arg == "--split") && i + 1 >= argc) return Usage();
      if (arg == "--set") {
        const std::string kv = argv[++i];
        const auto eq = kv.find('=');
        if (eq == std::string::npos) return Usage();
        fields::SetByName(options, kv.substr(0, eq), kv.substr(eq + 1), "link option");
      } else if (arg == "--radius") {
        radius = std::atoi(argv[++i]);
      } else if (arg == "--split") {
        split = std::atol(argv[++i]);
      } else if (arg.rfind("--", 0) == 0) {
        return Usage();
      } else {
        maps.push_back(arg);
      }
    }
    if (maps.size() != 2) return Usage();
    RequireValid(options, "link options");
    TopologicalMap map = AppendSession(LoadMap(maps[0]), LoadMap(maps[1]));
    const auto start = std::chrono::steady_clock::now();
    const sessions::LinkResult links = sessions::LinkSession(map, 1, options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    map.edges.insert(map.edges.end(), links.edges.begin(), links.edges.end());
    const std::uint32_t frames_b = map.SessionFrames(1).second.value - map.SessionFrames(1).first.value;
    const std::uint32_t s = split < 0 ? frames_b / 2 : static_cast<std::uint32_t>(std::min<long>(split, frames_b));
    nlohmann::json out = {{"maps", maps},
                          {"link_options", fields::ToJson(options)},
                          {"radius", radius},
                          {"link_s", seconds},
                          {"frame_pairs_examined", links.pairs.size()},
                          {"frame_pairs_verified", std::count_if(links.pairs.begin(), links.pairs.end(), [](const sessions::FramePairLink& p) { return p.verified; })},
                          {"parts", nlohmann::json::array()}};
    for (const Part& p : {Part{"all", 0, frames_b}, Part{"before_split", 0, s}, Part{"from_split", s, frames_b}})
      out["parts"].push_back(Score(map, p, radius));
    std::cout << out.dump(2) << "\n";
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
