// robohop query (plain and relational CLIP queries) and the text endpoints
// of robohop plan.
#include <algorithm>
#include <memory>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "robohop/cli/model_commands.h"
#include "robohop/core/error.h"
#include "robohop/core/rle.h"
#include "robohop/llm/llm_parser.h"
#include "robohop/models/clip_text_encoder.h"
#include "robohop/models/runtime.h"
#include "robohop/queries/relational.h"
#include "robohop/queries/stuff.h"
#include "robohop/queries/text_query.h"
#include "robohop/storage/map_store.h"
#include "robohop/visualization/draw.h"

namespace robohop::cli {

namespace {

Vector Embed(TextEncoder& encoder, const std::string& text) {
  const Matrix m = encoder.Encode({text});
  return m.row(0).transpose();
}

Json NodeJson(const TopologicalMap& map, NodeId id, float score) {
  const Node& n = map.nodes[id.value];
  const Segment& s = map.segments[id.value];
  return {{"node", id.value},
          {"frame", n.frame.value},
          {"segment", n.segment_index},
          {"score", score},
          {"x", n.x},
          {"y", n.y},
          {"bbox", {s.bbox.x, s.bbox.y, s.bbox.width, s.bbox.height}},
          {"area", s.area},
          {"image", map.frames[n.frame.value].source_path}};
}

Json ScoresJson(const TopologicalMap& map, const std::vector<NodeScore>& scores) {
  Json out = Json::array();
  for (std::size_t i = 0; i < scores.size(); ++i) {
    Json j = NodeJson(map, scores[i].node, scores[i].score);
    j["rank"] = i + 1;
    out.push_back(j);
  }
  return out;
}

// Panels (one per distinct frame, at most 4) of the frames holding `groups`'
// nodes, each group's segments tinted and outlined in its colour.
cv::Mat DrawMatched(const TopologicalMap& map,
                    const std::vector<std::pair<std::vector<NodeId>, cv::Scalar>>& groups) {
  std::vector<FrameId> frames;
  for (const auto& [nodes, colour] : groups)
    for (NodeId id : nodes) {
      const FrameId f = map.nodes[id.value].frame;
      if (std::find(frames.begin(), frames.end(), f) == frames.end() && frames.size() < 4) frames.push_back(f);
    }
  std::vector<cv::Mat> panels;
  for (FrameId f : frames) {
    cv::Mat panel = LoadFrameImage(map, f).clone();
    for (const auto& [nodes, colour] : groups)
      for (NodeId id : nodes) {
        if (map.nodes[id.value].frame != f) continue;
        const cv::Mat mask = DecodeMask(map.segments[id.value].mask);
        cv::Mat tint(panel.size(), panel.type(), colour);
        cv::Mat blended;
        cv::addWeighted(panel, 0.45, tint, 0.55, 0, blended);
        blended.copyTo(panel, mask);
        std::vector<std::vector<cv::Point>> contours;
        cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
        cv::drawContours(panel, contours, -1, colour, 2);
        cv::putText(panel, std::to_string(id.value), {static_cast<int>(map.nodes[id.value].x),
                                                       static_cast<int>(map.nodes[id.value].y)},
                    cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      }
    cv::putText(panel, "frame " + std::to_string(f.value), {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    panels.push_back(panel);
  }
  if (panels.empty()) return cv::Mat(64, 64, CV_8UC3, cv::Scalar(128, 128, 128));
  for (cv::Mat& p : panels)
    if (p.rows != panels[0].rows) cv::resize(p, p, {p.cols * panels[0].rows / p.rows, panels[0].rows});
  cv::Mat out;
  cv::hconcat(panels, out);
  return out;
}

std::vector<NodeId> Ids(const std::vector<NodeScore>& scores) {
  std::vector<NodeId> ids;
  for (const NodeScore& s : scores) ids.push_back(s.node);
  return ids;
}

struct Parsed {
  std::optional<RelationalQuery> query;
  std::string parser = "built-in";
  std::string warning;
};

Parsed Parse(const QueryCommand& c) {
  Parsed p;
  if (c.plain) return p;
  if (c.llm_url.empty()) {
    p.query = ParseRelational(c.text);
    return p;
  }
  LlmOptions lo;
  lo.url = c.llm_url;
  lo.model = c.llm_model;
  lo.timeout_s = c.llm_timeout_s;
  const LlmRelationalParser parser(lo);
  auto fallback = [](const std::string& s) -> std::optional<LlmRelationalParse> {
    const auto q = ParseRelational(s);
    if (!q) return std::nullopt;
    return LlmRelationalParse{q->target, q->reference};
  };
  try {
    const LlmRelationalParse r = ParseWithFallback(parser, c.text, fallback, &p.warning);
    p.query = RelationalQuery{r.target, r.reference};
    p.parser = p.warning.empty() ? "llm" : "built-in";
  } catch (const Error& e) {
    p.warning = std::string(e.what()) + "; treated as a plain text query";
  }
  return p;
}

void CheckQuery(const QueryCommand& c) {
  Require(!c.text.empty(), "query: TEXT must not be empty");
  Require(c.top >= 1, "--top must be >= 1");
  Require(c.candidates >= 1, "--candidates must be >= 1");
}

// The query's JSON and the groups of nodes its figure shows.
Json Answer(const TopologicalMap& map, const MapClip& clip, const QueryCommand& c, const Parsed& parsed,
            std::vector<std::pair<std::vector<NodeId>, cv::Scalar>>& draw) {
  const std::vector<bool>* exclude = clip.stuff.empty() ? nullptr : &clip.stuff;
  Json out;
  out["map"] = c.map;
  out["query"] = c.text;
  out["clip_model"] = clip.model_dir;
  if (!parsed.warning.empty()) out["warning"] = parsed.warning;
  if (!parsed.query) {
    const auto scores = RankNodes(map, Embed(*clip.encoder, c.text), c.top, exclude);
    out["kind"] = "text";
    out["results"] = ScoresJson(map, scores);
    draw.push_back({Ids(scores), cv::Scalar(0, 200, 0)});
  } else {
    const RelationalQuery& q = *parsed.query;
    const Matrix e = clip.encoder->Encode({q.target, q.reference});
    const Planner planner(map, PlanMode::kIntraDt);
    const RelationalResult r = SelectRelational(map, planner, e.row(0).transpose(), e.row(1).transpose(),
                                                c.candidates, exclude);
    out["kind"] = "relational";
    out["parser"] = parsed.parser;
    out["target"] = q.target;
    out["reference"] = q.reference;
    out["target_candidates"] = ScoresJson(map, r.target_candidates);
    out["reference_candidates"] = ScoresJson(map, r.reference_candidates);
    out["found"] = r.found;
    if (r.found) {
      out["chosen"] = {{"target", NodeJson(map, r.target, 0)}, {"reference", NodeJson(map, r.reference, 0)}};
      out["chosen"]["target"].erase("score");
      out["chosen"]["reference"].erase("score");
      out["path_cost"] = r.path_cost;
      Json path = Json::array();
      for (NodeId id : r.path) path.push_back(id.value);
      out["path"] = path;
      draw.push_back({Ids(r.reference_candidates), cv::Scalar(0, 140, 255)});
      draw.push_back({Ids(r.target_candidates), cv::Scalar(0, 200, 0)});
      draw.push_back({{r.target}, cv::Scalar(255, 0, 255)});
    }
  }
  return out;
}

}  // namespace

Json AnswerQuery(const TopologicalMap& map, const MapClip& clip, const QueryCommand& c) {
  CheckQuery(c);
  std::vector<std::pair<std::vector<NodeId>, cv::Scalar>> draw;
  return Answer(map, clip, c, Parse(c), draw);
}

Json RunQuery(const QueryCommand& c) {
  CheckQuery(c);
  const TopologicalMap map = LoadMap(c.map);
  const Parsed parsed = Parse(c);  // before loading models: LLM errors show early
  MapClip clip = OpenMapClip(map, c.map, c.clip_model, c.device, c.include_stuff);
  std::vector<std::pair<std::vector<NodeId>, cv::Scalar>> draw;
  Json out = Answer(map, clip, c, parsed, draw);
  if (!c.draw_path.empty()) {
    WriteImage(c.draw_path, DrawMatched(map, draw));
    out["figure"] = c.draw_path;
  }
  return out;
}

std::string FormatQuery(const Json& r) {
  std::string out;
  if (r.contains("warning")) out += fmt::format("warning: {}\n", r["warning"].get<std::string>());
  auto list = [&](const Json& items) {
    for (const auto& x : items)
      out += fmt::format("  {}. node {} (frame {}, segment {}) score {:.3f}\n", x["rank"].get<int>(),
                         x["node"].get<std::uint32_t>(), x["frame"].get<std::uint32_t>(),
                         x["segment"].get<std::uint32_t>(), x["score"].get<float>());
  };
  if (r["kind"] == "text") {
    out += fmt::format("\"{}\": {} best matching nodes\n", r["query"].get<std::string>(), r["results"].size());
    list(r["results"]);
  } else {
    out += fmt::format("relational query ({} parser): target \"{}\", reference \"{}\"\n",
                       r["parser"].get<std::string>(), r["target"].get<std::string>(),
                       r["reference"].get<std::string>());
    out += "target candidates:\n";
    list(r["target_candidates"]);
    out += "reference candidates:\n";
    list(r["reference_candidates"]);
    if (!r["found"].get<bool>()) {
      out += "no target candidate reaches a reference candidate\n";
    } else {
      out += fmt::format("chosen: node {} (frame {}) near reference node {} (frame {}), {} intra-image hops\n",
                         r["chosen"]["target"]["node"].get<std::uint32_t>(),
                         r["chosen"]["target"]["frame"].get<std::uint32_t>(),
                         r["chosen"]["reference"]["node"].get<std::uint32_t>(),
                         r["chosen"]["reference"]["frame"].get<std::uint32_t>(), r["path_cost"].get<int>());
      std::vector<std::uint32_t> path = r["path"].get<std::vector<std::uint32_t>>();
      out += "path:";
      for (auto id : path) out += fmt::format(" {}", id);
      out += "\n";
    }
  }
  if (r.contains("figure")) out += fmt::format("figure written to {}\n", r["figure"].get<std::string>());
  return out;
}

PlanEndpoints ResolveTextEndpoints(const TopologicalMap& map, const std::string& map_path,
                                   const PlanEndpoints& ends, Json* matches) {
  if (ends.from_text.empty() && ends.to_text.empty()) return ends;
  RequireUsage(ends.from_text.empty() || (!ends.from_node && !ends.from_frame),
          "give only one of --from, --from-frame and --from-text");
  RequireUsage(ends.to_text.empty() || (!ends.to_node && !ends.to_frame),
          "give only one of --to, --to-frame and --to-text");
  MapClip clip = OpenMapClip(map, map_path, ends.clip_model, ends.device, false);
  const std::vector<bool>* exclude = clip.stuff.empty() ? nullptr : &clip.stuff;
  PlanEndpoints out = ends;
  auto resolve = [&](const std::string& text, std::optional<std::uint32_t>& node, const char* side) {
    if (text.empty()) return;
    const auto best = RankNodes(map, Embed(*clip.encoder, text), 1, exclude);
    Require(!best.empty(), fmt::format("--{}-text \"{}\": the map has no eligible node", side, text));
    node = best[0].node.value;
    if (matches) {
      (*matches)[side] = NodeJson(map, best[0].node, best[0].score);
      (*matches)[side]["text"] = text;
    }
  };
  resolve(ends.from_text, out.from_node, "from");
  resolve(ends.to_text, out.to_node, "to");
  out.from_text.clear();
  out.to_text.clear();
  return out;
}

}  // namespace robohop::cli
