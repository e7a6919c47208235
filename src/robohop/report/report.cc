#include "robohop/report/report.h"

#include "robohop/core/error.h"

namespace robohop::report {

Json NodeKeyJson(const TopologicalMap& map, NodeId node) {
  const NodeKey key = map.KeyOf(node);
  return {{"session", map.SessionId(key.session)}, {"index", key.index}};
}

Json SessionRefJson(const TopologicalMap& map, std::uint32_t session) {
  const std::string name = session < map.sessions.size() ? map.sessions[session].name : std::string();
  return {{"index", session}, {"id", map.SessionId(session)}, {"name", name}};
}

Json PlanJson(const TopologicalMap& map, const PlanResult& plan, PlanMode mode) {
  Json out;
  out["mode"] = PlanModeName(mode);
  out["status"] = plan.status == PlanResult::Status::kFound ? "found" : "unreachable";
  out["cost"] = plan.cost;
  Json nodes = Json::array();
  Json sessions = Json::array();
  std::optional<std::uint32_t> last_session;
  for (NodeId id : plan.nodes) {
    const Node& n = map.nodes[id.value];
    const NodeKey key = map.KeyOf(id);
    nodes.push_back({{"node", id.value}, {"frame", n.frame.value}, {"segment", n.segment_index},
                     {"x", n.x}, {"y", n.y},
                     {"key", {{"session", map.SessionId(key.session)}, {"index", key.index}}},
                     {"session", key.session}});
    if (last_session != key.session) sessions.push_back(SessionRefJson(map, key.session));
    last_session = key.session;
  }
  out["nodes"] = nodes;
  out["sessions"] = sessions;
  Json edges = Json::array();
  int hops = 0;
  for (std::size_t i = 0; i < plan.edges.size(); ++i) {
    // The planner's type: intra, inter or cross-session (issue 26).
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

Json LocalizationJson(const QueryLocalization& r, const TopologicalMap* map) {
  Json matches = Json::array();
  for (const auto& m : r.matches) {
    matches.push_back({{"segment", m.query_segment}, {"node", m.node.value}, {"frame", m.frame.value},
                       {"similarity", m.similarity}});
    if (map && m.node.value < map->NumNodes()) matches.back()["key"] = NodeKeyJson(*map, m.node);
  }
  Json out = {{"path", r.path},
              {"frame", r.frame ? Json(r.frame->value) : Json(nullptr)},
              {"votes", r.votes},
              {"segments", r.segments},
              {"verified_matches", r.verified_matches},
              {"matches", matches}};
  out["session"] = r.session ? Json{{"index", *r.session}, {"id", r.session_id}, {"name", r.session_name}}
                             : Json(nullptr);
  return out;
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
  for (std::uint32_t i = 0; i < map.NumSessions(); ++i) {
    MapSummary::Session r;
    if (i < map.sessions.size()) {
      const Session& record = map.sessions[i];
      r.id = record.id;
      r.name = record.name;
      r.created = record.created;
      r.source = record.source;
      r.descriptor_name = record.descriptor_name;
      r.descriptor_dim = static_cast<long>(record.descriptor_dim);
    } else {  // the implicit session of a map made in memory
      r.descriptor_name = s.descriptor_name;
      r.descriptor_dim = s.descriptor_dim;
    }
    const auto [first_frame, last_frame] = map.SessionFrames(i);
    const auto [first_node, last_node] = map.SessionNodes(i);
    r.first_frame = first_frame.value;
    r.frames = last_frame.value - first_frame.value;
    r.first_node = first_node.value;
    r.nodes = last_node.value - first_node.value;
    s.sessions.push_back(std::move(r));
  }
  s.cross_session_edges = map.CountEdges(EdgeType::kCrossSession);
  s.stale_nodes = map.stale_nodes.size();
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
  Json sessions = Json::array();
  for (const MapSummary::Session& r : s.sessions)
    sessions.push_back({{"id", r.id},
                        {"name", r.name},
                        {"created", r.created},
                        {"source", r.source},
                        {"first_frame", r.first_frame},
                        {"frames", r.frames},
                        {"first_node", r.first_node},
                        {"nodes", r.nodes},
                        {"descriptor_name", r.descriptor_name},
                        {"descriptor_dim", r.descriptor_dim}});
  out["sessions"] = sessions;
  out["cross_session_edges"] = s.cross_session_edges;
  out["stale_nodes"] = s.stale_nodes;
  return out;
}

}  // namespace robohop::report
