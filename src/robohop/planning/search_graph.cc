#include "robohop/planning/search_graph.h"

#include <algorithm>
#include <functional>
#include <cstddef>
#include <numeric>
#include <queue>
#include <utility>
#include <string>

#include "robohop/core/error.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define ROBOHOP_HAVE_AVX512_BFS 1
#endif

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

namespace robohop::internal {

void Contract(const SearchGraph& graph, ContractedGraph* out) {
  Require(!graph.hubs, "planner: the contracted graph has no hubs");
  const std::uint32_t n = graph.num_nodes;
  const std::uint32_t* offsets = graph.offsets.data();
  const std::uint32_t* adjacency = graph.adjacency.data();
  // Union-find in `component` itself: every root the smallest node of its
  // set (the larger root is linked under the smaller), path halving, so
  // parent[u] <= u throughout.
  std::vector<std::uint32_t>& parent = out->component;
  parent.resize(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::uint32_t u = 0; u < n; ++u)
    for (std::uint32_t k = offsets[u], end = offsets[u + 1]; k < end; ++k) {
      const std::uint32_t v = adjacency[k] >> 1;
      if ((adjacency[k] & 1) || v < u) continue;  // weight 1, or seen from v
      const std::uint32_t a = find(u), b = find(v);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  // Components numbered by their smallest node, in place: at u (in id
  // order), parent[u] is u itself (a root: a new component) or a smaller
  // node of u's set, which holds its component already.
  std::uint32_t count = 0;
  for (std::uint32_t u = 0; u < n; ++u) {
    const std::uint32_t p = parent[u];
    parent[u] = p == u ? count++ : parent[p];
  }
  out->num_components = count;
  out->member_offsets.assign(static_cast<std::size_t>(count) + 1, 0);
  std::uint32_t* member_offsets = out->member_offsets.data();
  const std::uint32_t* component = out->component.data();
  for (std::uint32_t u = 0; u < n; ++u) ++member_offsets[component[u] + 1];
  for (std::uint32_t c = 0; c < count; ++c) member_offsets[c + 1] += member_offsets[c];
  out->members.resize(n);
  for (std::uint32_t u = 0; u < n; ++u)  // member_offsets[c] as c's cursor, shifted back after
    out->members[member_offsets[component[u]]++] = u;
  for (std::uint32_t c = count; c > 0; --c) member_offsets[c] = member_offsets[c - 1];
  member_offsets[0] = 0;
  // Rows: the components joined to each by a weight-1 edge, distinct (a
  // stamp per component), sorted; sized in a first pass, so the array is
  // allocated once (fresh pages are slow to fault in on VMs).
  std::vector<std::uint32_t> stamp(count, kNoVertex);
  // Each neighbour d of c once, with the unit edge u -> v that found it
  // first (members in id order, rows in CSR order).
  auto for_each_neighbour = [&](std::uint32_t c, auto&& visit) {
    for (std::uint32_t p = member_offsets[c], pe = member_offsets[c + 1]; p < pe; ++p) {
      const std::uint32_t u = out->members[p];
      for (std::uint32_t k = offsets[u], end = offsets[u + 1]; k < end; ++k) {
        if (!(adjacency[k] & 1)) continue;
        const std::uint32_t v = adjacency[k] >> 1;
        const std::uint32_t d = component[v];
        if (d == c || stamp[d] == c) continue;
        stamp[d] = c;
        visit(d, u, v);
      }
    }
  };
  out->offsets.assign(static_cast<std::size_t>(count) + 1, 0);
  std::uint32_t* row_offsets = out->offsets.data();
  for (std::uint32_t c = 0; c < count; ++c) {
    std::uint32_t size = 0;
    for_each_neighbour(c, [&](std::uint32_t, std::uint32_t, std::uint32_t) { ++size; });
    row_offsets[c + 1] = row_offsets[c] + size;
  }
  std::fill(stamp.begin(), stamp.end(), kNoVertex);
  out->adjacency.resize(row_offsets[count]);
  out->links.resize(row_offsets[count]);
  std::uint32_t* rows = out->adjacency.data();
  std::uint64_t* links = out->links.data();
  std::vector<std::pair<std::uint32_t, std::uint64_t>> row;
  for (std::uint32_t c = 0; c < count; ++c) {
    row.clear();
    for_each_neighbour(c, [&](std::uint32_t d, std::uint32_t u, std::uint32_t v) {
      row.push_back({d, (std::uint64_t{u} << 32) | v});
    });
    std::sort(row.begin(), row.end());
    for (std::size_t k = 0; k < row.size(); ++k) {
      rows[row_offsets[c] + k] = row[k].first;
      links[row_offsets[c] + k] = row[k].second;
    }
  }
}

namespace {

void Prepare(const ContractedGraph& g, ContractedState* s) {
  s->mark.resize(g.num_components);
  std::fill(s->mark.begin(), s->mark.end(), kNoVertex);
  s->visited.assign((static_cast<std::size_t>(g.num_components) + 63) / 64, 0);
  s->frontier.clear();
  s->next.clear();
}

// The components of `nodes`, each once, in the order of `nodes`.
void SeedComponents(const ContractedGraph& g, const std::vector<std::uint32_t>& nodes, std::uint32_t value,
                    ContractedState* s) {
  for (std::uint32_t u : nodes) {
    const std::uint32_t c = g.component[u];
    if (s->mark[c] != kNoVertex) continue;
    s->mark[c] = value == kNoVertex ? c : value;  // plans: a source is its own parent
    s->visited[c >> 6] |= std::uint64_t{1} << (c & 63);
    s->frontier.push_back(c);
  }
}

// One level: every unvisited neighbour of the frontier marked by `mark_of`
// (its parent, or the level's distance) and appended to `next`. With a
// target bitmap, returns the first target found (kNoVertex otherwise). The
// visited test reads a bitmap (1 bit per component: 25 KB at 200k
// components, in L1), not the marks.
template <class MarkOf>
std::uint32_t ExpandLevel(const ContractedGraph& g, ContractedState* s, const std::uint64_t* targets,
                          MarkOf mark_of) {
  const std::uint32_t* offsets = g.offsets.data();
  const std::uint32_t* adjacency = g.adjacency.data();
  std::uint32_t* mark = s->mark.data();
  std::uint64_t* visited = s->visited.data();
  const std::uint32_t* frontier = s->frontier.data();
  const std::size_t size = s->frontier.size();
  std::vector<std::uint32_t>& next = s->next;
  for (std::size_t i = 0; i < size; ++i) {
    if (i + 8 < size) __builtin_prefetch(adjacency + offsets[frontier[i + 8]]);
    if (i + 16 < size) __builtin_prefetch(offsets + frontier[i + 16]);
    const std::uint32_t u = frontier[i];
    for (std::uint32_t k = offsets[u], end = offsets[u + 1]; k < end; ++k) {
      const std::uint32_t v = adjacency[k];
      const std::uint64_t bit = std::uint64_t{1} << (v & 63);
      if (visited[v >> 6] & bit) continue;
      visited[v >> 6] |= bit;
      mark[v] = mark_of(u);
      if (targets && ((targets[v >> 6] >> (v & 63)) & 1)) return v;
      next.push_back(v);
    }
  }
  return kNoVertex;
}

#if ROBOHOP_HAVE_AVX512_BFS
// ExpandLevel with AVX-512: a row's entries 16 at a time, their visited
// bits gathered (the bitmap read as 32-bit words: little-endian, the same
// bits), only the unvisited lanes handled one by one. A row's entries are
// distinct, so a lane's bit is never set by another lane of its vector.
template <class MarkOf>
__attribute__((target("avx512f"))) std::uint32_t ExpandLevelAvx512(const ContractedGraph& g, ContractedState* s,
                                                                    const std::uint64_t* targets, MarkOf mark_of) {
  const std::uint32_t* offsets = g.offsets.data();
  const std::uint32_t* adjacency = g.adjacency.data();
  std::uint32_t* mark = s->mark.data();
  std::uint32_t* visited = reinterpret_cast<std::uint32_t*>(s->visited.data());
  const std::uint32_t* frontier = s->frontier.data();
  const std::size_t size = s->frontier.size();
  std::vector<std::uint32_t>& next = s->next;
  const __m512i low5 = _mm512_set1_epi32(31), one = _mm512_set1_epi32(1);
  for (std::size_t i = 0; i < size; ++i) {
    if (i + 8 < size) __builtin_prefetch(adjacency + offsets[frontier[i + 8]]);
    if (i + 16 < size) __builtin_prefetch(offsets + frontier[i + 16]);
    const std::uint32_t u = frontier[i];
    for (std::uint32_t k = offsets[u], end = offsets[u + 1]; k < end; k += 16) {
      const __mmask16 lanes = end - k >= 16 ? __mmask16(0xffff) : __mmask16((1u << (end - k)) - 1);
      const __m512i v = _mm512_maskz_loadu_epi32(lanes, adjacency + k);
      const __m512i words = _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), lanes, _mm512_srli_epi32(v, 5),
                                                        visited, 4);
      const __m512i bits = _mm512_sllv_epi32(one, _mm512_and_si512(v, low5));
      for (unsigned fresh = _mm512_mask_testn_epi32_mask(lanes, words, bits); fresh; fresh &= fresh - 1) {
        const std::uint32_t w = adjacency[k + static_cast<std::uint32_t>(__builtin_ctz(fresh))];
        visited[w >> 5] |= 1u << (w & 31);
        mark[w] = mark_of(u);
        if (targets && ((targets[w >> 6] >> (w & 63)) & 1)) return w;
        next.push_back(w);
      }
    }
  }
  return kNoVertex;
}

#endif

bool& Avx512Allowed() {
  static bool allowed = true;
  return allowed;
}

template <class MarkOf>
std::uint32_t Expand(const ContractedGraph& g, ContractedState* s, const std::uint64_t* targets, MarkOf mark_of) {
#if ROBOHOP_HAVE_AVX512_BFS
  static const bool avx512 = __builtin_cpu_supports("avx512f");
  if (avx512 && Avx512Allowed()) return ExpandLevelAvx512(g, s, targets, mark_of);
#endif
  return ExpandLevel(g, s, targets, mark_of);
}

bool Has(const std::vector<std::uint64_t>& bits, std::uint32_t i) { return (bits[i >> 6] >> (i & 63)) & 1; }

}  // namespace

bool UseAvx512Bfs(bool allowed) {
  Avx512Allowed() = allowed;
#if ROBOHOP_HAVE_AVX512_BFS
  return __builtin_cpu_supports("avx512f") && allowed;
#else
  return false;
#endif
}

void ContractedPlan(const SearchGraph& graph, const ContractedGraph& g, const std::vector<std::uint32_t>& sources,
                    const std::vector<std::uint32_t>& targets, ContractedState* s, std::vector<std::uint32_t>* nodes,
                    std::vector<bool>* hop) {
  nodes->clear();
  hop->clear();
  Prepare(g, s);
  s->targets.assign((static_cast<std::size_t>(g.num_components) + 63) / 64, 0);
  for (std::uint32_t t : targets) {
    const std::uint32_t c = g.component[t];
    s->targets[c >> 6] |= std::uint64_t{1} << (c & 63);
  }
  SeedComponents(g, sources, kNoVertex, s);
  std::uint32_t reached = kNoVertex;
  for (std::uint32_t c : s->frontier)
    if (Has(s->targets, c)) {
      reached = c;
      break;
    }
  while (reached == kNoVertex && !s->frontier.empty()) {
    reached = Expand(g, s, s->targets.data(), [](std::uint32_t u) { return u; });
    std::swap(s->frontier, s->next);
    s->next.clear();
  }
  if (reached == kNoVertex) return;
  // The component path, source first (`order` reused).
  std::vector<std::uint32_t>& path = s->order;
  path.clear();
  for (std::uint32_t c = reached;; c = s->mark[c]) {
    path.push_back(c);
    if (s->mark[c] == c) break;
  }
  std::reverse(path.begin(), path.end());
  // Expansion: in each component, a BFS over its weight-0 edges from where
  // the path enters it to where it leaves (the link of the component edge
  // to the next; the first target in the last). Only the rows of the nodes
  // walked are read: no component lookups in the cold node-level arrays.
  const std::uint32_t* offsets = graph.offsets.data();
  const std::uint32_t* adjacency = graph.adjacency.data();
  std::vector<std::uint32_t> entries;
  for (std::uint32_t u : sources)
    if (g.component[u] == path[0]) entries.push_back(u);
  // The node-level arrays are cold (tens of MB at 1M nodes) and each
  // component's walk needs the one before: the members, their row offsets
  // and rows of the components ahead are prefetched, a stage a step.
  auto prefetch = [&](std::size_t i, int stage) {
    if (i >= path.size()) return;
    const std::uint32_t p0 = g.member_offsets[path[i]], p1 = g.member_offsets[path[i] + 1];
    if (stage == 0) {
      __builtin_prefetch(g.members.data() + p0);
      return;
    }
    for (std::uint32_t p = p0; p < p1; ++p)
      __builtin_prefetch(stage == 1 ? static_cast<const void*>(offsets + g.members[p])
                                    : static_cast<const void*>(adjacency + offsets[g.members[p]]));
  };
  for (std::size_t i = 0; i < path.size(); ++i) {
    prefetch(i + 6, 0);
    prefetch(i + 4, 1);
    prefetch(i + 2, 2);
    const std::uint32_t c = path[i], base = g.member_offsets[c];
    const bool last = i + 1 == path.size();
    std::uint32_t exit = kNoVertex, into = kNoVertex;
    if (!last) {  // the link to the next component (rows are sorted)
      const std::uint32_t* row = g.adjacency.data() + g.offsets[c];
      const std::uint32_t* row_end = g.adjacency.data() + g.offsets[c + 1];
      const std::uint32_t* it = std::lower_bound(row, row_end, path[i + 1]);
      const std::uint64_t link = g.links[static_cast<std::size_t>(it - g.adjacency.data())];
      exit = static_cast<std::uint32_t>(link >> 32);
      into = static_cast<std::uint32_t>(link);
    }
    // A member's index in the component (members are sorted by id).
    const std::uint32_t* first = g.members.data() + base;
    const std::uint32_t* end_member = g.members.data() + g.member_offsets[c + 1];
    auto local = [&](std::uint32_t u) -> std::uint32_t& {
      return s->local[static_cast<std::size_t>(std::lower_bound(first, end_member, u) - first)];
    };
    s->local.assign(g.NumMembers(c), kNoVertex);
    s->queue.clear();
    for (std::uint32_t u : entries) {
      std::uint32_t& l = local(u);
      if (l != kNoVertex) continue;
      l = u;  // an entry is its own parent
      s->queue.push_back(u);
    }
    std::uint32_t reached_node = kNoVertex;
    for (std::size_t head = 0; head < s->queue.size(); ++head) {
      const std::uint32_t u = s->queue[head];
      if (last ? std::binary_search(targets.begin(), targets.end(), u) : u == exit) {
        reached_node = u;
        break;
      }
      for (std::uint32_t k = offsets[u], end = offsets[u + 1]; k < end; ++k) {
        if (adjacency[k] & 1) continue;
        const std::uint32_t v = adjacency[k] >> 1;
        std::uint32_t& l = local(v);
        if (l != kNoVertex) continue;
        l = u;
        s->queue.push_back(v);
      }
    }
    if (reached_node == kNoVertex) throw Error("planner: internal error: a component on the plan has no exit");
    // The walk entry -> exit, appended.
    const std::size_t start = nodes->size();
    for (std::uint32_t v = reached_node;; v = local(v)) {
      nodes->push_back(v);
      if (local(v) == v) break;
    }
    std::reverse(nodes->begin() + static_cast<std::ptrdiff_t>(start), nodes->end());
    if (i > 0) hop->push_back(true);
    for (std::size_t k = start + 1; k < nodes->size(); ++k) hop->push_back(false);
    entries.assign(1, into);
  }
}

namespace {

// Every component's distance in levels from the components of `sources`
// into s->mark (kNoVertex where unreachable); with `order`, the components
// reached, in BFS order.
void LevelBfs(const ContractedGraph& g, const std::vector<std::uint32_t>& sources, ContractedState* s,
              std::vector<std::uint32_t>* order) {
  Prepare(g, s);
  SeedComponents(g, sources, 0, s);
  if (order) order->assign(s->frontier.begin(), s->frontier.end());
  for (std::uint32_t level = 1; !s->frontier.empty(); ++level) {
    Expand(g, s, nullptr, [level](std::uint32_t) { return level; });
    if (order) order->insert(order->end(), s->next.begin(), s->next.end());
    std::swap(s->frontier, s->next);
    s->next.clear();
  }
}

}  // namespace

void ContractedDistances(const ContractedGraph& g, const std::vector<std::uint32_t>& sources, ContractedState* s,
                         int unreachable, std::vector<int>* out) {
  LevelBfs(g, sources, s, nullptr);
  const std::uint32_t n = static_cast<std::uint32_t>(g.component.size());
  out->resize(n);
  int* o = out->data();
  const std::uint32_t* component = g.component.data();
  const std::uint32_t* mark = s->mark.data();
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t d = mark[component[i]];
    o[i] = d == kNoVertex ? unreachable : static_cast<int>(d);
  }
}

void ContractedLexicographic(const SearchGraph& graph, const ContractedGraph& g,
                             const std::vector<std::uint32_t>& sources, ContractedState* s,
                             std::vector<std::uint32_t>* hops, std::vector<std::uint32_t>* steps) {
  LevelBfs(g, sources, s, &s->order);
  const std::uint32_t n = graph.num_nodes;
  hops->assign(n, kInfinity);
  steps->assign(n, kInfinity);
  std::uint32_t* st = steps->data();
  const std::uint32_t* offsets = graph.offsets.data();
  const std::uint32_t* adjacency = graph.adjacency.data();
  const std::uint32_t* mark = s->mark.data();
  const std::uint32_t* component = g.component.data();
  // Starts of one component: (steps, node), merged in order with the BFS FIFO.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> starts, fifo;
  for (std::uint32_t c : s->order) {
    const std::uint32_t level = mark[c];
    starts.clear();
    if (level == 0) {
      for (std::uint32_t u : sources)
        if (component[u] == c) starts.push_back({0, u});
    } else {
      for (std::uint32_t p = g.member_offsets[c], pe = g.member_offsets[c + 1]; p < pe; ++p) {
        const std::uint32_t u = g.members[p];
        std::uint32_t best = kInfinity;
        for (std::uint32_t k = offsets[u], end = offsets[u + 1]; k < end; ++k) {
          if (!(adjacency[k] & 1)) continue;
          const std::uint32_t v = adjacency[k] >> 1;
          if (mark[component[v]] == level - 1) best = std::min(best, st[v]);
        }
        if (best != kInfinity) starts.push_back({best, u});
      }
      std::sort(starts.begin(), starts.end());
    }
    fifo.clear();
    std::size_t a = 0, b = 0;
    while (a < starts.size() || b < fifo.size()) {
      const bool from_starts = b == fifo.size() || (a < starts.size() && starts[a].first <= fifo[b].first);
      const auto [d, u] = from_starts ? starts[a++] : fifo[b++];
      if (st[u] != kInfinity) continue;  // settled already, no later
      st[u] = d;
      (*hops)[u] = level;
      for (std::uint32_t k = offsets[u], end = offsets[u + 1]; k < end; ++k)
        if (!(adjacency[k] & 1) && st[adjacency[k] >> 1] == kInfinity) fifo.push_back({d + 1, adjacency[k] >> 1});
    }
  }
}

}  // namespace robohop::internal
