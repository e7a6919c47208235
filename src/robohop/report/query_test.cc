#include "robohop/report/query.h"

#include <cmath>

#include <gtest/gtest.h>

#include "robohop/queries/fake_text_encoder.h"

namespace robohop {
namespace {

using Json = nlohmann::json;

// Frame 0: nodes 0-1 (intra); frame 1: node 2, inter 1-2. CLIP x = "red",
// y = "blue".
TopologicalMap Map() {
  TopologicalMap map = testing::MapWithClip({2, 1}, {{1, 0, 0}, {0, 0, 1}, {0, 1, 0}});
  map.frames[0].source_path = "a.png";
  map.frames[1].source_path = "b.png";
  map.segments[2].bbox = BoundingBox{1, 2, 3, 4};
  map.edges = {MakeEdge(NodeId(0), NodeId(1), EdgeType::kIntra), MakeEdge(NodeId(1), NodeId(2), EdgeType::kInter, 0.9f)};
  map.Validate();
  return map;
}

TEST(QueryJson, TextAnswerHasTheRankedNodes) {
  const TopologicalMap map = Map();
  testing::FakeTextEncoder e(3);
  e.Add("blue", {0, 1, 0});
  QueryRequest r;
  r.text = "blue";
  r.top = 1;
  QueryAnswer a = AnswerQuery(map, e, nullptr, r);
  a.map = "m.db";
  a.clip_model = "clip";
  const Json want = Json::parse(R"({"map": "m.db", "query": "blue", "clip_model": "clip", "kind": "text",
    "results": [{"rank": 1, "node": 2, "frame": 1, "segment": 0, "score": 1.0, "x": 0.0, "y": 1.0,
                 "bbox": [1, 2, 3, 4], "area": 102, "image": "b.png"}]})");
  EXPECT_EQ(report::QueryJson(map, a), want) << report::QueryJson(map, a).dump();
}

TEST(QueryJson, RelationalAnswerHasCandidatesChoiceAndPath) {
  const TopologicalMap map = Map();
  testing::FakeTextEncoder e(3);
  e.Add("red", {1, 0, 0});
  e.Add("blue", {0, 1, 0});
  QueryRequest r;
  r.text = "the closest red to the blue";
  r.candidates = 1;
  QueryParse p = ParseQuery(r);
  p.warning = "a warning";
  const Json j = report::QueryJson(map, AnswerQuery(map, e, nullptr, r, p));
  EXPECT_EQ(j["kind"], "relational");
  EXPECT_EQ(j["parser"], "built-in");
  EXPECT_EQ(j["warning"], "a warning");
  EXPECT_EQ(j["target"], "red");
  EXPECT_EQ(j["reference"], "blue");
  EXPECT_EQ(j["found"], true);
  EXPECT_EQ(j["target_candidates"].size(), 1u);
  EXPECT_EQ(j["target_candidates"][0]["node"], 0);
  EXPECT_EQ(j["reference_candidates"][0]["node"], 2);
  EXPECT_EQ(j["chosen"]["target"]["node"], 0);
  EXPECT_FALSE(j["chosen"]["target"].contains("score"));
  EXPECT_EQ(j["chosen"]["reference"]["image"], "b.png");
  EXPECT_EQ(j["path"], Json::parse("[0, 1, 2]"));
  EXPECT_EQ(j["path_cost"], 1);
  for (const char* key : {"map", "query", "clip_model"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_FALSE(j.contains("results"));
}

}  // namespace
}  // namespace robohop
