// Segment-level global planning (RoboHop Sec. III-D): shortest paths with
// inter-image edges of weight 0 and intra-image edges of weight 1. Intra-DT
// and DA-All search the contracted graph (issue 28: each component of the
// weight-0 edges one vertex, built once with the planner; a plain BFS, the
// paths expanded back to nodes); Intra-All's virtual hubs a 0-1 BFS over the
// nodes. Both equal Dijkstra on these weights, in O(N + E).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "robohop/core/fields.h"
#include "robohop/core/map.h"

namespace robohop {

enum class PlanMode {
  kIntraDt,   // the map's Delaunay intra edges + its inter edges (default)
  kIntraAll,  // any two segments of one image are one hop apart (never
              // materialized: a virtual hub per frame)
  kDaAll,     // DA-All baseline: Delaunay intra edges + an inter edge from
              // every segment to its argmax in each frame of the window of
              // its session, no threshold (recomputed from the map's
              // descriptors), + the map's cross-session edges as stored
};

// The names, once (core/fields.h): the CLI's --mode, the viewer's ?mode=.
inline constexpr fields::EnumName<PlanMode> kPlanModeNames[] = {
    {PlanMode::kIntraDt, "intra-dt"}, {PlanMode::kIntraAll, "intra-all"}, {PlanMode::kDaAll, "da-all"}};
constexpr std::span<const fields::EnumName<PlanMode>> EnumNames(PlanMode) { return kPlanModeNames; }

const char* PlanModeName(PlanMode mode);     // "intra-dt" / "intra-all" / "da-all"
PlanMode ParsePlanMode(const std::string&);  // any case; throws robohop::Error

struct PlanEdge {
  EdgeType type;  // kIntra (a hop), kInter (two images of one session) or
                  // kCrossSession (images of two sessions, issue 26)
  int weight;     // 1 intra, 0 inter and cross-session
};

// A run of consecutive plan nodes joined by inter edges: one persistent
// segment followed across frames. Plans are tracks joined by hops.
struct SegmentTrack {
  std::size_t first_step = 0;  // index into PlanResult::nodes
  std::size_t last_step = 0;   // inclusive
};

// kUnreachable: cost 0 and nodes/edges/tracks empty. A source that is also a
// target gives cost 0 and a single node (one track).
struct PlanResult {
  enum class Status { kFound, kUnreachable };
  Status status = Status::kUnreachable;
  int cost = 0;                  // number of intra-image hops
  std::vector<NodeId> nodes;     // source ... target
  std::vector<PlanEdge> edges;   // edges[i] joins nodes[i] and nodes[i+1]
  std::vector<SegmentTrack> tracks;
};

class Planner {
 public:
  // Builds the adjacency for `mode` (O(N + E)); keeps a reference to `map`,
  // which must outlive the planner and not change. kIntraDt uses map.edges
  // as stored; kIntraAll its inter edges plus a virtual hub per frame;
  // kDaAll recomputes Delaunay intra edges from node centroids and DA-All
  // inter edges (every t'-t in [1, da_all_window], both frames of one
  // session) from map.descriptors, and keeps the map's cross-session edges.
  // Throws robohop::Error on a malformed map (nodes not grouped by frame, an
  // edge out of range, descriptor rows != nodes for kDaAll) or
  // da_all_window < 1 with kDaAll.
  Planner(const TopologicalMap& map, PlanMode mode, int da_all_window = 3);
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  // Cheapest path from any of `sources` to any of `targets` (one
  // multi-source search, stopping at the first target found). Throws
  // robohop::Error on an id out of range or an empty set. Every step is an
  // edge of the planning graph, typed and weighted as above; the cost is
  // the number of hops. Deterministic: among equally cheap paths, the one
  // the search (sources and neighbours in increasing id order) reaches
  // first; on the contracted graph (Intra-DT, DA-All) each hop between two
  // components of that path is the first found between them (their nodes
  // in id order), and each component is crossed by the fewest inter-image
  // steps from where the path enters it to where it leaves (the first
  // target in the last). Thread-safe (const, no shared scratch);
  // O(N + E) time (on the contracted graph: its components and their
  // edges, plus the components on the path) and about 8 bytes per node
  // (4 per component) of scratch.
  PlanResult Plan(const std::vector<NodeId>& sources, const std::vector<NodeId>& targets) const;

  // Path length (hops) from every node to the nearest node of `goals`, in one
  // search from the goal set; `unreachable` (kUnreachable unless given, the
  // Python module's -1) where no path exists. O(N + E).
  static constexpr int kUnreachable = std::numeric_limits<int>::max();
  std::vector<int> DistancesTo(const std::vector<NodeId>& goals, int unreachable = kUnreachable) const;

  // DistancesTo, and per node the fewest inter-image (zero-cost) edges over
  // its fewest-hop paths to `goals`: how far along its segment track the
  // node is from the goal or the next hop, progress the hop count cannot
  // see (navigation uses it to tell a robot advancing along a track from a
  // stalled one). kUnreachable where no path exists. On the contracted
  // graph a BFS over the components, then a BFS in each from its nodes
  // joined to the level before, O(N + E); with Intra-All's hubs one
  // Dijkstra search, O((N + E) log N).
  struct DistanceField {
    std::vector<int> hops;
    std::vector<int> track_steps;
  };
  DistanceField DistanceFieldTo(const std::vector<NodeId>& goals) const;

  // All nodes of a frame (for --from-frame / --to-frame), in id order.
  // Throws robohop::Error when the frame is out of range.
  std::vector<NodeId> NodesOfFrame(FrameId frame) const;

  PlanMode mode() const { return mode_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  PlanMode mode_;
};

}  // namespace robohop
