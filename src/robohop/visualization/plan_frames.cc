// PlanFrames and PlanPanels.
#include <algorithm>
#include <cmath>

#include "robohop/core/error.h"
#include "robohop/visualization/draw.h"
#include "robohop/visualization/draw_style.h"

namespace robohop {
namespace vis {

FrameId FrameOfStep(const TopologicalMap& map, const PlanResult& plan, std::size_t i) {
  return map.nodes[plan.nodes[i].value].frame;
}

bool IsHop(const TopologicalMap& map, const PlanResult& plan, std::size_t i) {
  return i > 0 && FrameOfStep(map, plan, i) == FrameOfStep(map, plan, i - 1);
}

bool IsCrossSession(const TopologicalMap& map, const PlanResult& plan, std::size_t i) {
  return i > 0 && map.frames[FrameOfStep(map, plan, i).value].session !=
                      map.frames[FrameOfStep(map, plan, i - 1).value].session;
}

void RequireMaxPanels(int max_panels, const std::string& what) {
  Require(max_panels >= 1, what + ": max_panels must be >= 1, got " + std::to_string(max_panels));
}

}  // namespace vis

std::vector<FrameId> PlanFrames(const TopologicalMap& map, const PlanResult& plan) {
  std::vector<FrameId> frames;
  std::vector<char> seen(map.frames.size(), 0);
  for (std::size_t i = 0; i < plan.nodes.size(); ++i) {
    const NodeId n = plan.nodes[i];
    Require(n.valid() && n.value < map.nodes.size(),
            "plan: node " + std::to_string(n.value) + " (step " + std::to_string(i) +
                ") is outside the map (" + std::to_string(map.nodes.size()) + " nodes)");
    const FrameId f = map.nodes[n.value].frame;
    Require(f.value < map.frames.size(), "plan: node " + std::to_string(n.value) +
                                             " refers to a missing frame");
    if (!seen[f.value]) {
      seen[f.value] = 1;
      frames.push_back(f);
    }
  }
  return frames;
}

std::vector<std::size_t> PlanPanels(const TopologicalMap& map, const PlanResult& plan,
                                    int max_panels) {
  vis::RequireMaxPanels(max_panels, "PlanPanels");
  const std::vector<FrameId> frames = PlanFrames(map, plan);
  const std::size_t n = frames.size(), m = static_cast<std::size_t>(max_panels);
  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  if (n <= m) return all;
  std::vector<char> chosen(n, 0);
  std::size_t count = 0;
  auto take = [&](std::size_t i) { if (!chosen[i] && count < m) { chosen[i] = 1; ++count; } };
  take(0);
  take(n - 1);
  std::vector<std::size_t> index_of(map.frames.size(), 0);
  for (std::size_t i = 0; i < n; ++i) index_of[frames[i].value] = i;
  // Both frames of each step between sessions (issue 26), in plan order.
  for (std::size_t i = 1; i < plan.nodes.size(); ++i)
    if (vis::IsCrossSession(map, plan, i)) {
      take(index_of[vis::FrameOfStep(map, plan, i - 1).value]);
      take(index_of[vis::FrameOfStep(map, plan, i).value]);
    }
  // Frames where the plan hops, evenly thinned when they do not all fit.
  std::vector<std::size_t> hop_frames;
  for (std::size_t i = 1; i < plan.nodes.size(); ++i) {
    if (!vis::IsHop(map, plan, i)) continue;
    const std::size_t k = index_of[vis::FrameOfStep(map, plan, i).value];
    if (!chosen[k] && (hop_frames.empty() || hop_frames.back() != k)) hop_frames.push_back(k);
  }
  const std::size_t slots = m - count;
  if (hop_frames.size() <= slots) {
    for (std::size_t k : hop_frames) take(k);
  } else if (slots > 0) {
    for (std::size_t j = 0; j < slots; ++j) {
      const double pos = slots == 1 ? 0.5 * (hop_frames.size() - 1)
                                    : static_cast<double>(j) * (hop_frames.size() - 1) / (slots - 1);
      take(hop_frames[static_cast<std::size_t>(std::lround(pos))]);
    }
  }
  // The rest: the frame farthest from any chosen one, repeatedly.
  // O(m * n log m).
  std::vector<std::size_t> sorted;
  for (std::size_t i = 0; i < n; ++i) if (chosen[i]) sorted.push_back(i);
  while (count < m) {
    std::size_t best = 0, best_gap = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (chosen[i]) continue;
      const auto it = std::lower_bound(sorted.begin(), sorted.end(), i);
      std::size_t gap = n;
      if (it != sorted.end()) gap = *it - i;
      if (it != sorted.begin()) gap = std::min(gap, i - *(it - 1));
      if (gap > best_gap) { best_gap = gap; best = i; }
    }
    take(best);
    sorted.insert(std::lower_bound(sorted.begin(), sorted.end(), best), best);
  }
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < n; ++i) if (chosen[i]) out.push_back(i);
  return out;
}

}  // namespace robohop
