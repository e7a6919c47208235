// Internal to the planning module: the CSR adjacency the planner searches and
// its 0-1 BFS. Not part of the public API.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "robohop/core/types.h"

namespace robohop::internal {

inline constexpr std::uint32_t kNoVertex = std::numeric_limits<std::uint32_t>::max();
inline constexpr std::uint32_t kInfinity = 0x7fffffffu;  // distances stay below
inline constexpr std::uint32_t kDoneBit = 0x80000000u;   // set once a vertex is final

// Vertices 0..num_nodes-1 are map nodes. With hubs (Intra-All), vertex
// num_nodes + f is frame f's hub: node -> hub weight 1, hub -> node weight 0
// (the hub edges are implicit, from node_frame and frame_offsets).
// Explicit edges are undirected and stored in both rows, packed as
// (neighbour << 1) | weight, sorted by neighbour, one entry per neighbour
// (the lighter weight kept).
struct SearchGraph {
  std::uint32_t num_nodes = 0;
  std::uint32_t num_frames = 0;
  std::vector<std::uint32_t> offsets;        // num_nodes + 1
  std::vector<std::uint32_t> adjacency;      // packed entries
  std::vector<std::uint32_t> frame_offsets;  // num_frames + 1
  std::vector<std::uint32_t> node_frame;     // num_nodes, only with hubs
  bool hubs = false;

  std::uint32_t NumVertices() const { return num_nodes + (hubs ? num_frames : 0); }
};

// One list of edges to add, with the types to keep.
struct EdgeList {
  const std::vector<Edge>* edges;
  bool keep_intra;
  bool keep_inter;          // kInter: two images of one session
  bool keep_cross_session;  // kCrossSession: images of two sessions
};

// Fills offsets/adjacency of `graph` (num_nodes set) from the lists:
// intra weight 1, inter and cross-session weight 0. O(N + E). Throws robohop::Error on an edge
// endpoint out of range.
void BuildAdjacency(const std::vector<EdgeList>& lists, SearchGraph* graph);

// Per-vertex search record: distance (with kDoneBit once final) and parent
// (kNoVertex for a source; unset for unreached vertices), side by side so a
// relaxation touches one cache line.
struct SearchSlot {
  std::uint32_t dist;
  std::uint32_t parent;
};

// Scratch of one search, reusable across searches (the planner keeps a pool
// of them: fresh pages are slow to fault in). 16 bytes per vertex.
struct SearchState {
  std::unique_ptr<SearchSlot[]> slots;
  std::unique_ptr<std::uint32_t[]> current;  // FIFO of the distance being settled
  std::unique_ptr<std::uint32_t[]> next;     // FIFO of that distance + 1
  std::size_t capacity = 0;

  std::uint32_t Distance(std::uint32_t v) const { return slots[v].dist & ~kDoneBit; }
  std::uint32_t Parent(std::uint32_t v) const { return slots[v].parent; }
};

// Reversed multi-source search from `sources` (node ids) with
// lexicographic costs: (hops, track steps), a weight-1 edge adding one hop
// and a weight-0 node-node edge (inter-image) one track step; hub edges
// add their hop only. Fills hops/steps for the nodes (kInfinity where
// unreachable). The hop part equals ZeroOneBfs's distance; the step part
// is the fewest inter-image edges over the fewest-hop paths. Binary-heap
// Dijkstra, O((V + E) log V).
void LexicographicDistances(const SearchGraph& graph, const std::vector<std::uint32_t>& sources,
                            std::vector<std::uint32_t>* hops, std::vector<std::uint32_t>* steps);

// Multi-source 0-1 BFS from `sources` (node ids, distinct), in its
// two-bucket form: a FIFO of the vertices at the distance being settled
// (weight-0 edges append to it) and one for the next distance (weight-1
// edges). Equivalent to the deque form, but the FIFO order lets the loop
// prefetch the rows it will visit (measured 113 -> 70 ms on a 1M-node map).
// Each vertex enters each FIFO at most once per distance, so both are
// bounded by the vertex count. `reversed` searches the transposed graph
// (only hub edges differ). With a target mask (one bit per node), stops at
// the first target settled and returns it; otherwise (or when none is
// reachable) returns kNoVertex after settling everything reachable.
// Deterministic: sources in the given order, neighbours in CSR order.
// O(V + E).
std::uint32_t ZeroOneBfs(const SearchGraph& graph, const std::vector<std::uint32_t>& sources,
                         bool reversed, const std::vector<std::uint64_t>* target_mask,
                         SearchState* state);

// The graph plans and distances search when there are no hubs (Intra-DT,
// DA-All): every component of the weight-0 (inter-image and cross-session)
// edges of a SearchGraph is one vertex, the weight-1 edges between two
// components one unit edge (deduplicated; those within a component
// dropped). The 0-1 distance between two nodes is the BFS distance between
// their components, and a node path is recovered by walking each component
// on a component path over its weight-0 edges. Components are numbered by
// their smallest node, so that a map recorded along a drive keeps its
// neighbours close in memory; rows sorted. 8 bytes per node, 8 per
// component and 12 per unit edge between components (both directions).
struct ContractedGraph {
  std::uint32_t num_components = 0;
  std::vector<std::uint32_t> component;       // per node: its component
  std::vector<std::uint32_t> member_offsets;  // num_components + 1
  std::vector<std::uint32_t> members;         // nodes by component, in id order within one
  std::vector<std::uint32_t> offsets;         // num_components + 1
  std::vector<std::uint32_t> adjacency;       // neighbour components
  std::vector<std::uint64_t> links;           // per entry: (node << 32) | node, the first
                                              // unit edge joining the two (plans' expansion)

  std::uint32_t NumMembers(std::uint32_t c) const { return member_offsets[c + 1] - member_offsets[c]; }
};

// Union-find over the weight-0 entries of `graph` (no hubs), then the
// component rows. O(N + E log d) for rows of d entries.
void Contract(const SearchGraph& graph, ContractedGraph* out);

// Scratch of the searches on a ContractedGraph, reusable (pooled with
// SearchState). 4 bytes per component plus the frontiers.
struct ContractedState {
  std::vector<std::uint32_t> mark;      // per component: parent (plans) or distance
  std::vector<std::uint64_t> visited;   // one bit per component
  std::vector<std::uint32_t> frontier;  // the level being expanded
  std::vector<std::uint32_t> next;      // the level being found
  std::vector<std::uint32_t> order;     // every component reached, in BFS order (fields)
  std::vector<std::uint64_t> targets;   // one bit per component
  std::vector<std::uint32_t> local;     // per member of one component: parent (expansion)
  std::vector<std::uint32_t> queue;     // expansion FIFO
};

// Single- or multi-pair plan: BFS from the components of `sources` (node
// ids, sorted, distinct), stopping at the first component holding a node
// of `targets` (sorted, distinct) found; each component found at most once,
// neighbours in row order, sources in the given order. Returns the node
// path (empty when no target is reachable) and, per step, whether it is a
// hop (weight 1). The path is expanded component by component along the
// component path: each component edge by its link (the first unit edge
// found between the two: members in id order, rows in CSR order), and in
// each component a BFS over its weight-0 edges from where the path enters
// it (the sources in the first) to where it leaves (the first target in the
// last). So every step is an edge of `graph` and the hops are as many as
// the BFS levels (the 0-1 distance). O(C + E') for the search, O(size +
// edges) of the components on the path for the expansion.
void ContractedPlan(const SearchGraph& graph, const ContractedGraph& contracted,
                    const std::vector<std::uint32_t>& sources, const std::vector<std::uint32_t>& targets,
                    ContractedState* state, std::vector<std::uint32_t>* nodes, std::vector<bool>* hop);

// Distance in hops from every node to the nearest of `sources` (node ids):
// a level-synchronous BFS over the components, each node taking its
// component's distance (kInfinity where unreachable). O(N + C + E').
void ContractedDistances(const ContractedGraph& contracted, const std::vector<std::uint32_t>& sources,
                         ContractedState* state, int unreachable, std::vector<int>* out);

// Whether the contracted BFS may use its AVX-512 level expansion (on CPUs
// that have it; the default); returns whether it will. For tests of the
// portable loop. Not thread-safe: call before searching.
bool UseAvx512Bfs(bool allowed);

// LexicographicDistances on the contracted graph: the hops as above, then
// the track steps component by component in BFS order, each component a
// BFS over its weight-0 edges from its nodes with a unit edge to the level
// before (starting at the fewest steps among those neighbours; the goals
// at 0), the starts merged in order of their steps. Same values as
// LexicographicDistances, O(N + E) without a heap.
void ContractedLexicographic(const SearchGraph& graph, const ContractedGraph& contracted,
                             const std::vector<std::uint32_t>& sources, ContractedState* state,
                             std::vector<std::uint32_t>* hops, std::vector<std::uint32_t>* steps);

}  // namespace robohop::internal
