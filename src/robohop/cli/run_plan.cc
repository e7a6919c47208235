// robohop plan / draw.
#include <cstdio>

#include <fmt/format.h>

#include "robohop/cli/commands.h"
#include "robohop/cli/model_commands.h"
#include "robohop/core/error.h"
#include "robohop/report/report.h"
#include "robohop/storage/map_store.h"
#include "robohop/visualization/draw.h"

namespace robohop::cli {

namespace {
std::vector<NodeId> Endpoint(const TopologicalMap& map, const Planner& planner,
                             const std::optional<std::uint32_t>& node,
                             const std::optional<std::uint32_t>& frame, const char* node_flag,
                             const char* frame_flag) {
  RequireUsage(node.has_value() != frame.has_value(),
          fmt::format("give exactly one of {} and {}", node_flag, frame_flag));
  if (node) {
    Require(*node < map.NumNodes(), fmt::format("{} {}: the map has nodes 0..{}", node_flag, *node,
                                                map.NumNodes() - 1));
    return {NodeId(*node)};
  }
  Require(*frame < map.NumFrames(), fmt::format("{} {}: the map has frames 0..{}", frame_flag, *frame,
                                                map.NumFrames() - 1));
  std::vector<NodeId> nodes = planner.NodesOfFrame(FrameId(*frame));
  Require(!nodes.empty(), fmt::format("{} {}: the frame has no nodes", frame_flag, *frame));
  return nodes;
}
}  // namespace

PlanResult PlanBetween(const TopologicalMap& map, const Planner& planner, const PlanEndpoints& e) {
  Require(e.from_text.empty() && e.to_text.empty(),
          "text endpoints must be resolved first (ResolveTextEndpoints)");
  const auto sources = Endpoint(map, planner, e.from_node, e.from_frame, "--from", "--from-frame");
  const auto targets = Endpoint(map, planner, e.to_node, e.to_frame, "--to", "--to-frame");
  return planner.Plan(sources, targets);
}

PlanReport RunPlan(const PlanCommand& c) {
  // The graph alone, unless a figure (masks), text endpoints (CLIP vectors)
  // or DA-All (which associates the descriptors) need more.
  MapParts parts;
  parts.masks = !c.draw_path.empty();
  parts.vectors = !c.endpoints.from_text.empty() || !c.endpoints.to_text.empty() || c.mode == PlanMode::kDaAll;
  PlanReport out;
  out.map = c.map;
  out.mode = c.mode;
  out.graph = std::make_shared<const TopologicalMap>(LoadMap(c.map, parts));
  const TopologicalMap& map = *out.graph;
  const Planner planner(map, c.mode);
  const PlanEndpoints ends = ResolveTextEndpoints(map, c.map, c.endpoints, &out.text_matches);
  out.plan = PlanBetween(map, planner, ends);
  if (!c.draw_path.empty() && out.plan.status == PlanResult::Status::kFound) {
    std::vector<cv::Mat> images;
    for (FrameId f : PlanFrames(map, out.plan)) images.push_back(LoadFrameImage(map, f));
    WriteImage(c.draw_path, DrawPlan(map, out.plan, images));
    out.figure = c.draw_path;
  }
  return out;
}

Json ResultJson(const PlanReport& r) {
  Json out = report::PlanJson(*r.graph, r.plan, r.mode);
  out["map"] = r.map;
  if (!r.text_matches.is_null()) out["text_matches"] = r.text_matches;
  if (!r.figure.empty()) out["figure"] = r.figure;
  return out;
}

std::string FormatPlan(const PlanReport& r) { return FormatPlan(ResultJson(r)); }

std::string FormatPlan(const Json& r) {
  if (r["status"] == "unreachable") return "no path: the goal is unreachable from the start\n";
  std::string texts;
  if (r.contains("text_matches"))
    for (const char* side : {"from", "to"})
      if (r["text_matches"].contains(side))
        texts += fmt::format("{} \"{}\": node {} (frame {}), CLIP score {:.3f}\n", side,
                             r["text_matches"][side]["text"].get<std::string>(),
                             r["text_matches"][side]["node"].get<std::uint32_t>(),
                             r["text_matches"][side]["frame"].get<std::uint32_t>(),
                             r["text_matches"][side]["score"].get<float>());
  std::string out = texts + fmt::format("{} plan: cost {} ({} intra-image hops), {} nodes in {} segment tracks\n",
                                r["mode"].get<std::string>(), r["cost"].get<int>(), r["hops"].get<int>(),
                                r["nodes"].size(), r["tracks"].size());
  for (const auto& t : r["tracks"]) {
    const auto& first = r["nodes"][t["first_step"].get<std::size_t>()];
    const auto& last = r["nodes"][t["last_step"].get<std::size_t>()];
    out += fmt::format("  track: node {} (frame {}) .. node {} (frame {}), {} steps\n",
                       first["node"].get<std::uint32_t>(), first["frame"].get<std::uint32_t>(),
                       last["node"].get<std::uint32_t>(), last["frame"].get<std::uint32_t>(),
                       t["last_step"].get<std::size_t>() - t["first_step"].get<std::size_t>() + 1);
  }
  // A plan across sessions (a merged map, issue 26): the sessions in the
  // order it passes them, and its steps between two sessions.
  if (r.contains("sessions") && r["sessions"].size() > 1) {
    std::string names;
    for (const auto& s : r["sessions"]) {
      const std::string name = s["name"].get<std::string>();
      names += fmt::format("{}{}", names.empty() ? "" : " -> ",
                           name.empty() ? fmt::format("session {}", s["index"].get<std::uint32_t>()) : name);
    }
    std::size_t cross = 0;
    for (const auto& e : r["edges"]) cross += e["type"] == "cross-session" ? 1 : 0;
    out += fmt::format("  sessions: {} ({} cross-session steps)\n", names, cross);
  }
  if (r.contains("figure")) out += fmt::format("figure written to {}\n", r["figure"].get<std::string>());
  return out;
}

namespace {
// LoadFrameImage, warning on stderr when the frame's image cannot be had
// (the figure is then drawn on gray that says why).
cv::Mat FrameImageOrWarn(const TopologicalMap& map, std::uint32_t frame) {
  std::string gap;
  cv::Mat image = LoadFrameImage(map, FrameId(frame), &gap);
  if (!gap.empty()) std::fprintf(stderr, "robohop: warning: frame %u drawn on gray: %s\n", frame, gap.c_str());
  return image;
}
}  // namespace

DrawReport RunDraw(const DrawCommand& c) {
  Require(!c.output.empty(), "--output: a PNG path is required");
  auto loaded = std::make_shared<const TopologicalMap>(LoadMap(c.map));
  const TopologicalMap& map = *loaded;
  auto check_frame = [&](std::uint32_t f, const char* flag) {
    Require(f < map.NumFrames(), fmt::format("{} {}: the map has frames 0..{}", flag, f, map.NumFrames() - 1));
  };
  DrawReport out;
  out.kind = c.kind;
  out.output = c.output;
  switch (c.kind) {
    case DrawCommand::Kind::kFrame:
      check_frame(c.frame_a, "frame");
      WriteImage(c.output, DrawFrame(map, FrameId(c.frame_a), FrameImageOrWarn(map, c.frame_a)));
      break;
    case DrawCommand::Kind::kMatches:
      check_frame(c.frame_a, "frame A");
      check_frame(c.frame_b, "frame B");
      WriteImage(c.output, DrawMatches(map, FrameId(c.frame_a), FrameImageOrWarn(map, c.frame_a),
                                     FrameId(c.frame_b), FrameImageOrWarn(map, c.frame_b)));
      break;
    case DrawCommand::Kind::kPlan: {
      const Planner planner(map, c.mode);
      const PlanResult plan = PlanBetween(map, planner, ResolveTextEndpoints(map, c.map, c.endpoints, nullptr));
      Require(plan.status == PlanResult::Status::kFound, "no path between the given endpoints");
      if (!c.pano.empty()) {
        WriteImage(c.output, DrawPanoPlanFigure(map, plan, c.mode, c.pano, c.pano_fov));
      } else {
        std::vector<cv::Mat> images;
        for (FrameId f : PlanFrames(map, plan)) images.push_back(LoadFrameImage(map, f));
        WriteImage(c.output, DrawPlan(map, plan, images));
      }
      out.pano = c.pano;
      out.graph = loaded;
      out.mode = c.mode;
      out.plan = plan;
      break;
    }
  }
  return out;
}

namespace {
const char* FigureName(const DrawReport& r) {
  switch (r.kind) {
    case DrawCommand::Kind::kFrame: return "frame";
    case DrawCommand::Kind::kMatches: return "matches";
    case DrawCommand::Kind::kPlan: break;
  }
  return r.pano.empty() ? "plan" : "pano plan";
}
}  // namespace

Json ResultJson(const DrawReport& r) {
  Json out;
  out["output"] = r.output;
  out["figure"] = FigureName(r);
  if (r.kind == DrawCommand::Kind::kPlan) {
    if (!r.pano.empty()) out["pano"] = r.pano;
    out["plan"] = report::PlanJson(*r.graph, r.plan, r.mode);
  }
  return out;
}

std::string FormatDraw(const DrawReport& r) { return fmt::format("{} figure written to {}\n", FigureName(r), r.output); }

}  // namespace robohop::cli
