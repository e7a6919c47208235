#include "robohop/planning/planner.h"

#include <algorithm>
#include <cctype>
#include <mutex>
#include <string>

#include "robohop/core/error.h"
#include "robohop/graph/edges.h"
#include "robohop/planning/search_graph.h"

namespace robohop {

using internal::kNoVertex;

const char* PlanModeName(PlanMode mode) { return fields::NameOf(mode); }

PlanMode ParsePlanMode(const std::string& text) {
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const auto& n : EnumNames(PlanMode{}))
    if (t == n.name) return n.value;
  throw Error("plan mode: unknown value '" + text + "' (expected " +
              fields::ChoicesText(fields::EnumChoices<PlanMode>().c_str()) + ")");
}

struct Planner::Impl {
  internal::SearchGraph graph;
  // Without hubs (Intra-DT, DA-All): the graph searched, the weight-0
  // components of `graph` as vertices (`graph` kept to expand paths).
  internal::ContractedGraph contracted;
  bool UseContracted() const { return !graph.hubs; }
  // Per node: its frame's session (Frame::session), to type a plan's
  // image-joining steps inter or cross-session.
  std::vector<std::uint32_t> node_session;
  // Reusable search scratch, one per concurrent call.
  struct Scratch {
    internal::SearchState search;         // the node-level 0-1 BFS (hubs)
    internal::ContractedState contracted;
  };
  mutable std::mutex pool_mutex;
  mutable std::vector<std::unique_ptr<Scratch>> pool;

  // Takes a scratch state from the pool for the lifetime of the lease.
  struct Lease {
    const Impl* impl;
    std::unique_ptr<Scratch> state;
    explicit Lease(const Impl* i) : impl(i) {
      std::lock_guard<std::mutex> lock(impl->pool_mutex);
      if (impl->pool.empty()) {
        state = std::make_unique<Scratch>();
      } else {
        state = std::move(impl->pool.back());
        impl->pool.pop_back();
      }
    }
    ~Lease() {
      std::lock_guard<std::mutex> lock(impl->pool_mutex);
      impl->pool.push_back(std::move(state));
    }
  };

  // Sorted, distinct node ids; throws on an empty set or an id out of range.
  std::vector<std::uint32_t> CheckedSet(const std::vector<NodeId>& ids, const char* what) const {
    Require(!ids.empty(), std::string("planner: the ") + what + " set is empty");
    std::vector<std::uint32_t> out;
    out.reserve(ids.size());
    for (NodeId id : ids) {
      Require(id.value < graph.num_nodes,
              std::string("planner: ") + what + " node " +
                  (id.valid() ? std::to_string(id.value) : std::string("<invalid>")) +
                  " is out of range (map has " + std::to_string(graph.num_nodes) + " nodes)");
      out.push_back(id.value);
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }
};

Planner::Planner(const TopologicalMap& map, PlanMode mode, int da_all_window)
    : impl_(std::make_unique<Impl>()), mode_(mode) {
  Require(mode == PlanMode::kIntraDt || mode == PlanMode::kIntraAll || mode == PlanMode::kDaAll,
          "planner: unknown plan mode");
  internal::SearchGraph& g = impl_->graph;
  g.frame_offsets = FrameOffsets(map);  // validates the node/frame layout
  Require(map.NumNodes() + map.NumFrames() < internal::kInfinity,
          "planner: the map is too large (nodes + frames must be < 2^31)");
  g.num_nodes = static_cast<std::uint32_t>(map.NumNodes());
  g.num_frames = static_cast<std::uint32_t>(map.NumFrames());
  impl_->node_session.reserve(map.NumNodes());
  for (const Node& n : map.nodes) impl_->node_session.push_back(map.frames[n.frame.value].session);
  switch (mode) {
    case PlanMode::kIntraDt:
      internal::BuildAdjacency({{&map.edges, true, true, true}}, &g);
      break;
    case PlanMode::kIntraAll:
      // Intra edges are implied by the hubs; only inter edges are stored.
      g.hubs = true;
      g.node_frame.resize(g.num_nodes);
      for (std::uint32_t i = 0; i < g.num_nodes; ++i) g.node_frame[i] = map.nodes[i].frame.value;
      internal::BuildAdjacency({{&map.edges, false, true, true}}, &g);
      break;
    case PlanMode::kDaAll: {
      Require(da_all_window >= 1, "planner: da_all_window must be >= 1 (got " +
                                      std::to_string(da_all_window) + ")");
      Require(map.NumNodes() == 0 || map.descriptors.cols() > 0,
              "planner: da-all associates the map's descriptors, and this map was loaded without them");
      const std::vector<Edge> intra = BuildIntraEdges(map, IntraMode::kDelaunay);
      GraphOptions options;
      options.inter_window = da_all_window;
      options.associate_all = true;
      options.fallback_edge = false;
      // Recomputed within each session (BuildInterEdges never pairs frames
      // of two sessions); the map's cross-session edges are kept as stored,
      // cost 0 like the inter edges.
      const std::vector<Edge> inter = BuildInterEdges(map, options);
      internal::BuildAdjacency({{&intra, true, false, false},
                                {&inter, false, true, false},
                                {&map.edges, false, false, true}},
                               &g);
      break;
    }
  }
  if (impl_->UseContracted()) internal::Contract(g, &impl_->contracted);
}

Planner::~Planner() = default;

PlanResult Planner::Plan(const std::vector<NodeId>& sources,
                         const std::vector<NodeId>& targets) const {
  const std::vector<std::uint32_t> src = impl_->CheckedSet(sources, "source");
  const std::vector<std::uint32_t> dst = impl_->CheckedSet(targets, "target");
  const internal::SearchGraph& g = impl_->graph;
  Impl::Lease lease(impl_.get());
  PlanResult result;
  std::vector<bool> hop;  // per step: weight 1
  if (impl_->UseContracted()) {
    std::vector<std::uint32_t> path;
    internal::ContractedPlan(g, impl_->contracted, src, dst, &lease.state->contracted, &path, &hop);
    if (path.empty()) {
      result.status = PlanResult::Status::kUnreachable;
      return result;
    }
    result.nodes.reserve(path.size());
    for (std::uint32_t v : path) result.nodes.push_back(NodeId(v));
  } else {
    std::vector<std::uint64_t> mask((g.num_nodes + 63) / 64, 0);
    for (std::uint32_t t : dst) mask[t >> 6] |= std::uint64_t{1} << (t & 63);
    internal::SearchState& state = lease.state->search;
    const std::uint32_t reached = internal::ZeroOneBfs(g, src, /*reversed=*/false, &mask, &state);
    if (reached == kNoVertex) {
      result.status = PlanResult::Status::kUnreachable;
      return result;
    }
    // Walk the parents back; hubs are dropped (node -> hub -> node is one
    // intra hop, weight 1).
    for (std::uint32_t v = reached; v != kNoVertex; v = state.Parent(v))
      if (v < g.num_nodes) result.nodes.push_back(NodeId(v));
    std::reverse(result.nodes.begin(), result.nodes.end());
    for (std::size_t k = 1; k < result.nodes.size(); ++k)
      hop.push_back(state.Distance(result.nodes[k].value) != state.Distance(result.nodes[k - 1].value));
  }
  result.status = PlanResult::Status::kFound;
  result.edges.reserve(result.nodes.size());
  for (std::size_t k = 1; k < result.nodes.size(); ++k) {
    // Weight 1 is a hop within an image; weight 0 joins two images, of one
    // session (inter) or of two (cross-session, issue 26).
    const std::uint32_t a = result.nodes[k - 1].value, b = result.nodes[k].value;
    const EdgeType type = hop[k - 1]                                          ? EdgeType::kIntra
                          : impl_->node_session[a] == impl_->node_session[b] ? EdgeType::kInter
                                                                             : EdgeType::kCrossSession;
    result.edges.push_back(PlanEdge{type, hop[k - 1] ? 1 : 0});
    result.cost += hop[k - 1] ? 1 : 0;
  }
  std::size_t first = 0;
  for (std::size_t k = 0; k < result.edges.size(); ++k)
    if (result.edges[k].type == EdgeType::kIntra) {
      result.tracks.push_back(SegmentTrack{first, k});
      first = k + 1;
    }
  result.tracks.push_back(SegmentTrack{first, result.nodes.size() - 1});
  return result;
}

std::vector<int> Planner::DistancesTo(const std::vector<NodeId>& goals, int unreachable) const {
  const std::vector<std::uint32_t> src = impl_->CheckedSet(goals, "goal");
  const internal::SearchGraph& g = impl_->graph;
  Impl::Lease lease(impl_.get());
  std::vector<int> out;
  if (impl_->UseContracted()) {
    internal::ContractedDistances(impl_->contracted, src, &lease.state->contracted, unreachable, &out);
    return out;
  }
  internal::SearchState& state = lease.state->search;
  internal::ZeroOneBfs(g, src, /*reversed=*/true, nullptr, &state);
  out.resize(g.num_nodes);
  for (std::uint32_t i = 0; i < g.num_nodes; ++i) {
    const std::uint32_t d = state.Distance(i);
    out[i] = d == internal::kInfinity ? unreachable : static_cast<int>(d);
  }
  return out;
}

Planner::DistanceField Planner::DistanceFieldTo(const std::vector<NodeId>& goals) const {
  const std::vector<std::uint32_t> src = impl_->CheckedSet(goals, "goal");
  std::vector<std::uint32_t> hops, steps;
  if (impl_->UseContracted()) {
    Impl::Lease lease(impl_.get());
    internal::ContractedLexicographic(impl_->graph, impl_->contracted, src, &lease.state->contracted, &hops, &steps);
  } else {
    internal::LexicographicDistances(impl_->graph, src, &hops, &steps);
  }
  DistanceField out;
  out.hops.resize(hops.size());
  out.track_steps.resize(steps.size());
  for (std::size_t i = 0; i < hops.size(); ++i) {
    const bool reached = hops[i] != internal::kInfinity;
    out.hops[i] = reached ? static_cast<int>(hops[i]) : kUnreachable;
    out.track_steps[i] = reached ? static_cast<int>(steps[i]) : kUnreachable;
  }
  return out;
}

std::vector<NodeId> Planner::NodesOfFrame(FrameId frame) const {
  const internal::SearchGraph& g = impl_->graph;
  Require(frame.value < g.num_frames,
          "planner: frame " + (frame.valid() ? std::to_string(frame.value) : std::string("<invalid>")) +
              " is out of range (map has " + std::to_string(g.num_frames) + " frames)");
  std::vector<NodeId> out;
  for (std::uint32_t i = g.frame_offsets[frame.value]; i < g.frame_offsets[frame.value + 1]; ++i)
    out.push_back(NodeId(i));
  return out;
}

}  // namespace robohop
