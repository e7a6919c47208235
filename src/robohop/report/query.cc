#include "robohop/report/query.h"

namespace robohop::report {

using Json = nlohmann::json;

namespace {

Json RankingJson(const TopologicalMap& map, const std::vector<NodeScore>& scores) {
  Json out = Json::array();
  for (std::size_t i = 0; i < scores.size(); ++i) {
    Json j = QueryNodeJson(map, scores[i].node, scores[i].score);
    j["rank"] = i + 1;
    out.push_back(j);
  }
  return out;
}

Json ChosenJson(const TopologicalMap& map, NodeId node) {
  Json j = QueryNodeJson(map, node, 0);
  j.erase("score");
  return j;
}

}  // namespace

Json QueryNodeJson(const TopologicalMap& map, NodeId id, float score) {
  const Node& n = map.nodes.at(id.value);
  const Segment& s = map.segments.at(id.value);
  return {{"node", id.value},
          {"frame", n.frame.value},
          {"segment", n.segment_index},
          {"score", score},
          {"x", n.x},
          {"y", n.y},
          {"bbox", {s.bbox.x, s.bbox.y, s.bbox.width, s.bbox.height}},
          {"area", s.area},
          {"image", map.frames.at(n.frame.value).source_path}};
}

Json QueryJson(const TopologicalMap& map, const QueryAnswer& a) {
  Json out;
  out["map"] = a.map;
  out["query"] = a.query;
  out["clip_model"] = a.clip_model;
  if (!a.warning.empty()) out["warning"] = a.warning;
  out["kind"] = fields::NameOf(a.kind);
  if (a.kind == QueryKind::kText) {
    out["results"] = RankingJson(map, a.results);
    return out;
  }
  const RelationalResult& r = a.search;
  out["parser"] = fields::NameOf(a.parser);
  out["target"] = a.relational.target;
  out["reference"] = a.relational.reference;
  out["target_candidates"] = RankingJson(map, r.target_candidates);
  out["reference_candidates"] = RankingJson(map, r.reference_candidates);
  out["found"] = r.found;
  if (r.found) {
    out["chosen"] = {{"target", ChosenJson(map, r.target)}, {"reference", ChosenJson(map, r.reference)}};
    out["path_cost"] = r.path_cost;
    Json path = Json::array();
    for (NodeId id : r.path) path.push_back(id.value);
    out["path"] = path;
  }
  return out;
}

}  // namespace robohop::report
