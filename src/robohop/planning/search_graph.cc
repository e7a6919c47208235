#include "robohop/planning/search_graph.h"

#include <algorithm>
#include <functional>
#include <queue>
#include <utility>
#include <string>

#include "robohop/core/error.h"

namespace robohop::internal {

void BuildAdjacency(const std::vector<EdgeList>& lists, SearchGraph* graph) {
  const std::uint32_t n = graph->num_nodes;
  std::vector<std::uint32_t>& offsets = graph->offsets;
  offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  auto kept = [](const EdgeList& list, const Edge& e) {
    switch (e.type) {
      case EdgeType::kIntra: return list.keep_intra;
      case EdgeType::kInter: return list.keep_inter;
      case EdgeType::kCrossSession: return list.keep_cross_session;
    }
    return false;
  };
  for (const EdgeList& list : lists)
    for (const Edge& e : *list.edges) {
      if (!kept(list, e)) continue;
      if (e.source.value >= n || e.target.value >= n)  // message built only on failure
        throw Error("planner: edge (" + std::to_string(e.source.value) + ", " +
                    std::to_string(e.target.value) + ") is out of range (" + std::to_string(n) +
                    " nodes)");
      if (e.source == e.target) continue;
      ++offsets[e.source.value + 1];
      ++offsets[e.target.value + 1];
    }
  for (std::uint32_t i = 0; i < n; ++i) offsets[i + 1] += offsets[i];
  std::vector<std::uint32_t>& adjacency = graph->adjacency;
  adjacency.assign(offsets[n], 0);
  {
    std::vector<std::uint32_t> cursor(offsets.begin(), offsets.end() - 1);
    for (const EdgeList& list : lists)
      for (const Edge& e : *list.edges) {
        if (!kept(list, e) || e.source == e.target) continue;
        const std::uint32_t w = e.type == EdgeType::kIntra ? 1 : 0;
        adjacency[cursor[e.source.value]++] = (e.target.value << 1) | w;
        adjacency[cursor[e.target.value]++] = (e.source.value << 1) | w;
      }
  }
  // Sort rows; keep one entry per neighbour (the lighter: weight is bit 0).
  std::uint32_t write = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t begin = offsets[i], end = offsets[i + 1];
    std::sort(adjacency.begin() + begin, adjacency.begin() + end);
    offsets[i] = write;
    for (std::uint32_t k = begin; k < end; ++k)
      if (k == begin || (adjacency[k] >> 1) != (adjacency[k - 1] >> 1))
        adjacency[write++] = adjacency[k];
  }
  offsets[n] = write;
  adjacency.resize(write);
  adjacency.shrink_to_fit();
}

std::uint32_t ZeroOneBfs(const SearchGraph& graph, const std::vector<std::uint32_t>& sources,
                         bool reversed, const std::vector<std::uint64_t>* target_mask,
                         SearchState* state) {
  const std::uint32_t n = graph.num_nodes, v_count = graph.NumVertices();
  if (state->capacity < v_count) {
    state->slots.reset(new SearchSlot[v_count]);
    state->current.reset(new std::uint32_t[v_count]);
    state->next.reset(new std::uint32_t[v_count]);
    state->capacity = v_count;
  }
  SearchSlot* slot = state->slots.get();
  for (std::uint32_t v = 0; v < v_count; ++v) slot[v].dist = kInfinity;
  std::uint32_t* current = state->current.get();
  std::uint32_t* next = state->next.get();
  std::size_t current_size = 0, next_size = 0;
  for (std::uint32_t s : sources) {
    if (slot[s].dist == 0) continue;
    slot[s] = SearchSlot{0, kNoVertex};
    current[current_size++] = s;
  }
  const std::uint32_t* offsets = graph.offsets.data();
  const std::uint32_t* adjacency = graph.adjacency.data();
  const std::uint64_t* targets = target_mask ? target_mask->data() : nullptr;
  const std::uint32_t node_to_hub = reversed ? 0 : 1, hub_to_node = reversed ? 1 : 0;
  while (current_size > 0) {
    for (std::size_t i = 0; i < current_size; ++i) {
      // Prefetch the records, then the adjacency rows, of vertices ahead.
      if (i + 16 < current_size) {
        const std::uint32_t ahead = std::min(current[i + 16], n);
        __builtin_prefetch(offsets + ahead);
        __builtin_prefetch(slot + current[i + 16]);
      }
      if (i + 8 < current_size && current[i + 8] < n)
        __builtin_prefetch(adjacency + offsets[current[i + 8]]);
      const std::uint32_t u = current[i];
      const std::uint32_t du = slot[u].dist;
      if (du & kDoneBit) continue;  // settled already (a stale copy)
      slot[u].dist = du | kDoneBit;
      if (targets && u < n && ((targets[u >> 6] >> (u & 63)) & 1)) return u;
      auto relax = [&](std::uint32_t v, std::uint32_t w) {
        const std::uint32_t dv = slot[v].dist, nd = du + w;
        if ((dv & kDoneBit) || nd >= dv) return;  // settled, or no better
        slot[v] = SearchSlot{nd, u};
        if (w) next[next_size++] = v; else current[current_size++] = v;
      };
      if (u < n) {
        for (std::uint32_t k = offsets[u], end = offsets[u + 1]; k < end; ++k)
          relax(adjacency[k] >> 1, adjacency[k] & 1);
        if (graph.hubs) relax(n + graph.node_frame[u], node_to_hub);
      } else {
        const std::uint32_t f = u - n;
        for (std::uint32_t v = graph.frame_offsets[f], end = graph.frame_offsets[f + 1]; v < end;
             ++v)
          relax(v, hub_to_node);
      }
    }
    std::swap(current, next);
    current_size = next_size;
    next_size = 0;
  }
  return kNoVertex;
}

void LexicographicDistances(const SearchGraph& graph, const std::vector<std::uint32_t>& sources,
                            std::vector<std::uint32_t>* hops, std::vector<std::uint32_t>* steps) {
  const std::uint32_t n = graph.num_nodes, v_count = graph.NumVertices();
  constexpr std::uint64_t kHop = std::uint64_t{1} << 32, kUnset = ~std::uint64_t{0};
  std::vector<std::uint64_t> cost(v_count, kUnset);
  using Item = std::pair<std::uint64_t, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  for (std::uint32_t s : sources)
    if (cost[s] != 0) heap.emplace(cost[s] = 0, s);
  auto relax = [&](std::uint32_t v, std::uint64_t c) {
    if (c < cost[v]) heap.emplace(cost[v] = c, v);
  };
  while (!heap.empty()) {
    const auto [c, u] = heap.top();
    heap.pop();
    if (c != cost[u]) continue;  // a stale entry
    if (u < n) {
      for (std::uint32_t k = graph.offsets[u], end = graph.offsets[u + 1]; k < end; ++k)
        relax(graph.adjacency[k] >> 1, c + ((graph.adjacency[k] & 1) ? kHop : 1));
      if (graph.hubs) relax(n + graph.node_frame[u], c);  // reversed: node -> hub is free
    } else {
      const std::uint32_t f = u - n;
      for (std::uint32_t v = graph.frame_offsets[f], end = graph.frame_offsets[f + 1]; v < end; ++v)
        relax(v, c + kHop);
    }
  }
  hops->assign(n, kInfinity);
  steps->assign(n, kInfinity);
  for (std::uint32_t i = 0; i < n; ++i)
    if (cost[i] != kUnset) {
      (*hops)[i] = static_cast<std::uint32_t>(cost[i] >> 32);
      (*steps)[i] = static_cast<std::uint32_t>(cost[i] & 0xffffffffu);
    }
}

}  // namespace robohop::internal
