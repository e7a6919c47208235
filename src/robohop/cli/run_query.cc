// robohop query (plain and relational CLIP queries) and the text endpoints
// of robohop plan.
#include <algorithm>
#include <cstdio>
#include <memory>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "robohop/cli/model_commands.h"
#include "robohop/core/error.h"
#include "robohop/core/rle.h"
#include "robohop/queries/answer.h"
#include "robohop/queries/text_query.h"
#include "robohop/report/query.h"
#include "robohop/storage/map_store.h"
#include "robohop/visualization/draw.h"

namespace robohop::cli {

namespace {

Vector Embed(TextEncoder& encoder, const std::string& text) {
  const Matrix m = encoder.Encode({text});
  return m.row(0).transpose();
}

using DrawGroups = std::vector<std::pair<std::vector<NodeId>, cv::Scalar>>;

// Panels (one per distinct frame, at most 4) of the frames holding `groups`'
// nodes, each group's segments tinted and outlined in its colour.
cv::Mat DrawMatched(const TopologicalMap& map, const DrawGroups& groups) {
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

// The figure's node groups: the ranking (green); or, when a target was
// found, the reference candidates (orange), the target candidates (green)
// and the chosen target (magenta).
DrawGroups Groups(const QueryAnswer& a) {
  if (a.kind == QueryKind::kText) return {{Ids(a.results), cv::Scalar(0, 200, 0)}};
  if (!a.search.found) return {};
  return {{Ids(a.search.reference_candidates), cv::Scalar(0, 140, 255)},
          {Ids(a.search.target_candidates), cv::Scalar(0, 200, 0)},
          {{a.search.target}, cv::Scalar(255, 0, 255)}};
}

}  // namespace

QueryReport RunQuery(const QueryCommand& c) {
  const QueryParse parsed = ParseQuery(c);  // before loading anything: bad input and LLM errors show early
  QueryReport out;
  out.graph = std::make_shared<const TopologicalMap>(LoadMap(c.map));
  const TopologicalMap& map = *out.graph;
  MapClip clip = OpenMapClip(map, c.map, c.clip_model, c.device, c.include_stuff, c.index, [](const std::string& w) {
    std::fprintf(stderr, "robohop: warning: %s\n", w.c_str());
  });
  out.answer = AnswerQuery(map, *clip.encoder, clip.stuff.empty() ? nullptr : &clip.stuff, c, parsed, clip.index.get());
  out.answer.map = c.map;
  out.answer.clip_model = clip.model_dir;
  if (!c.draw_path.empty()) {
    WriteImage(c.draw_path, DrawMatched(map, Groups(out.answer)));
    out.figure = c.draw_path;
  }
  return out;
}

Json ResultJson(const QueryReport& r) {
  Json out = report::QueryJson(*r.graph, r.answer);
  if (!r.figure.empty()) out["figure"] = r.figure;
  return out;
}

std::string FormatQuery(const QueryReport& r) {
  const TopologicalMap& map = *r.graph;
  const QueryAnswer& a = r.answer;
  std::string out;
  if (!a.warning.empty()) out += fmt::format("warning: {}\n", a.warning);
  auto list = [&](const std::vector<NodeScore>& ranking) {
    for (std::size_t i = 0; i < ranking.size(); ++i) {
      const Node& n = map.nodes.at(ranking[i].node.value);
      out += fmt::format("  {}. node {} (frame {}, segment {}) score {:.3f}\n", i + 1, ranking[i].node.value,
                         n.frame.value, n.segment_index, ranking[i].score);
    }
  };
  auto frame = [&](NodeId id) { return map.nodes.at(id.value).frame.value; };
  if (a.kind == QueryKind::kText) {
    out += fmt::format("\"{}\": {} best matching nodes\n", a.query, a.results.size());
    list(a.results);
  } else {
    out += fmt::format("relational query ({} parser): target \"{}\", reference \"{}\"\n", fields::NameOf(a.parser),
                       a.relational.target, a.relational.reference);
    out += "target candidates:\n";
    list(a.search.target_candidates);
    out += "reference candidates:\n";
    list(a.search.reference_candidates);
    if (!a.search.found) {
      out += "no target candidate reaches a reference candidate\n";
    } else {
      out += fmt::format("chosen: node {} (frame {}) near reference node {} (frame {}), {} intra-image hops\n",
                         a.search.target.value, frame(a.search.target), a.search.reference.value,
                         frame(a.search.reference), a.search.path_cost);
      out += "path:";
      for (NodeId id : a.search.path) out += fmt::format(" {}", id.value);
      out += "\n";
    }
  }
  if (!r.figure.empty()) out += fmt::format("figure written to {}\n", r.figure);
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
    const auto best = RankNodes(map, Embed(*clip.encoder, text), 1, exclude, clip.index.get());
    Require(!best.empty(), fmt::format("--{}-text \"{}\": the map has no eligible node", side, text));
    node = best[0].node.value;
    if (matches) {
      (*matches)[side] = report::QueryNodeJson(map, best[0].node, best[0].score);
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
