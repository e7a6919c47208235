#include "robohop/report/report.h"

#include "robohop/core/error.h"

namespace robohop::report {

Json PlanJson(const TopologicalMap& map, const PlanResult& plan, PlanMode mode) {
  Json out;
  out["mode"] = PlanModeName(mode);
  out["status"] = plan.status == PlanResult::Status::kFound ? "found" : "unreachable";
  out["cost"] = plan.cost;
  Json nodes = Json::array();
  for (NodeId id : plan.nodes) {
    const Node& n = map.nodes[id.value];
    nodes.push_back({{"node", id.value}, {"frame", n.frame.value}, {"segment", n.segment_index},
                     {"x", n.x}, {"y", n.y}});
  }
  out["nodes"] = nodes;
  Json edges = Json::array();
  int hops = 0;
  for (std::size_t i = 0; i < plan.edges.size(); ++i) {
    edges.push_back({{"source", plan.nodes[i].value}, {"target", plan.nodes[i + 1].value},
                     {"type", EdgeTypeName(plan.edges[i].type)}, {"weight", plan.edges[i].weight}});
    if (plan.edges[i].type == EdgeType::kIntra) ++hops;
  }
  out["edges"] = edges;
  out["hops"] = hops;
  Json tracks = Json::array();
  for (const SegmentTrack& t : plan.tracks) {
    tracks.push_back({{"first_step", t.first_step}, {"last_step", t.last_step},
                      {"first_frame", map.nodes[plan.nodes[t.first_step].value].frame.value},
                      {"last_frame", map.nodes[plan.nodes[t.last_step].value].frame.value}});
  }
  out["tracks"] = tracks;
  return out;
}

Json LocalizationJson(const QueryLocalization& r) {
  Json matches = Json::array();
  for (const auto& m : r.matches)
    matches.push_back({{"segment", m.query_segment}, {"node", m.node.value}, {"frame", m.frame.value},
                       {"similarity", m.similarity}});
  return {{"path", r.path},
          {"frame", r.frame ? Json(r.frame->value) : Json(nullptr)},
          {"votes", r.votes},
          {"segments", r.segments},
          {"verified_matches", r.verified_matches},
          {"matches", matches}};
}

NavigationStepReport ReportNavigationStep(const navigation::NavigationStep& s, const TopologicalMap* map) {
  const navigation::Command& c = s.command;
  NavigationStepReport r;
  r.step = s.step;
  r.state = navigation::ControlStateName(c.state);
  r.reason = navigation::StopReasonName(s.reason);
  r.v = c.v;
  r.omega = c.omega;
  r.matches = c.matches.size();
  r.path_length = s.path_length;
  r.final = s.Final();
  if (c.target) {
    r.target_node = c.target->value;
    r.plan_step = c.plan_step;
  }
  if (c.localized_frame)
    r.localized_frame = c.localized_frame->value;
  else if (c.target && s.target_frame)
    r.localized_frame = s.target_frame->value;
  else if (c.target && map && c.target->value < map->NumNodes())
    r.localized_frame = map->nodes[c.target->value].frame.value;
  return r;
}

Json NavigationStepJson(const NavigationStepReport& r) {
  Json out = {{"step", r.step},         {"state", r.state},     {"reason", r.reason},
              {"v", r.v},               {"omega", r.omega},     {"matches", r.matches},
              {"path_length", r.path_length}};
  if (r.localized_frame) out["localized_frame"] = *r.localized_frame;
  if (r.target_node) {
    out["target_node"] = *r.target_node;
    out["plan_step"] = r.plan_step;
  }
  return out;
}

Json NavigationStepJson(const navigation::NavigationStep& s) { return NavigationStepJson(ReportNavigationStep(s)); }

MapSummary Summarize(const TopologicalMap& map, std::optional<int> schema_version) {
  MapSummary s;
  s.frames = map.NumFrames();
  s.nodes = map.NumNodes();
  s.intra_edges = map.CountEdges(EdgeType::kIntra);
  s.inter_edges = map.CountEdges(EdgeType::kInter);
  s.descriptor_name = map.descriptor_name;
  s.descriptor_dim = static_cast<long>(map.descriptors.cols());
  s.has_clip = map.clip.has_value();
  s.clip_dim = map.clip ? static_cast<long>(map.clip->cols()) : 0;
  s.keypoints = !map.keypoints.empty();
  if (!map.frames.empty()) {
    s.frame_width = map.frames[0].width;
    s.frame_height = map.frames[0].height;
  }
  s.schema_version = schema_version;
  if (!map.build_options_json.empty()) {
    s.build_options = Json::parse(map.build_options_json, nullptr, /*allow_exceptions=*/false);
    Require(!s.build_options.is_discarded(), "the map's recorded build options are not JSON");
  }
  return s;
}

Json MapSummaryJson(const MapSummary& s) {
  Json out;
  out["frames"] = s.frames;
  out["nodes"] = s.nodes;
  out["intra_edges"] = s.intra_edges;
  out["inter_edges"] = s.inter_edges;
  out["descriptor_name"] = s.descriptor_name;
  out["descriptor_dim"] = s.descriptor_dim;
  out["has_clip"] = s.has_clip;
  out["clip_dim"] = s.clip_dim;
  out["keypoints"] = s.keypoints;
  out["frame_size"] = Json::array({s.frame_width, s.frame_height});
  if (s.schema_version) out["schema_version"] = *s.schema_version;
  out["build_options"] = s.build_options;
  return out;
}

}  // namespace robohop::report
