#include "robohop/queries/answer.h"

#include <cmath>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/queries/fake_text_encoder.h"

namespace robohop {
namespace {

using testing::Ids;

TopologicalMap Map() { return testing::RelationalMap(); }

testing::FakeTextEncoder Encoder() {
  testing::FakeTextEncoder e(3);
  e.Add("chair", {1, 0, 0});
  e.Add("window", {0, 1, 0});
  e.Add("the closest chair to the window", {0, 0, 1});
  return e;
}

QueryRequest Request(const std::string& text) {
  QueryRequest r;
  r.text = text;
  return r;
}

TEST(AnswerQuery, PlainTextRanksTheNodes) {
  const TopologicalMap map = Map();
  testing::FakeTextEncoder e = Encoder();
  QueryRequest r = Request("chair");
  r.top = 2;
  const QueryAnswer a = AnswerQuery(map, e, nullptr, r);
  EXPECT_EQ(a.kind, QueryKind::kText);
  EXPECT_EQ(a.query, "chair");
  EXPECT_EQ(Ids(a.results), (std::vector<std::uint32_t>{0, 5}));
  EXPECT_EQ(e.calls, (std::vector<std::vector<std::string>>{{"chair"}}));
  EXPECT_TRUE(a.warning.empty());
}

TEST(AnswerQuery, RelationalSentenceSearchesTargetNearReference) {
  const TopologicalMap map = Map();
  testing::FakeTextEncoder e = Encoder();
  const QueryAnswer a = AnswerQuery(map, e, nullptr, Request("the closest chair to the window"));
  EXPECT_EQ(a.kind, QueryKind::kRelational);
  EXPECT_EQ(a.parser, QueryParser::kBuiltIn);
  EXPECT_EQ(a.relational, (RelationalQuery{"chair", "window"}));
  EXPECT_EQ(e.calls, (std::vector<std::vector<std::string>>{{"chair", "window"}}));  // one call
  ASSERT_TRUE(a.search.found);
  EXPECT_EQ(a.search.target, NodeId(5));  // one hop from 6, the best target 0 is five
  EXPECT_EQ(a.search.reference, NodeId(6));
  EXPECT_EQ(Ids(a.search.target_candidates), (std::vector<std::uint32_t>{0, 5, 8}));
}

TEST(AnswerQuery, PlainRequestAndExcludedNodes) {
  const TopologicalMap map = Map();
  testing::FakeTextEncoder e = Encoder();
  QueryRequest r = Request("the closest chair to the window");
  r.plain = true;
  std::vector<bool> exclude(map.NumNodes(), false);
  exclude[0] = true;
  const QueryAnswer a = AnswerQuery(map, e, &exclude, r);
  EXPECT_EQ(a.kind, QueryKind::kText);
  for (const NodeScore& s : a.results) EXPECT_NE(s.node, NodeId(0));
}

TEST(AnswerQuery, UnreachableLlmFallsBackWithAWarning) {
  QueryRequest r = Request("the closest chair to the window");
  r.llm.url = "http://127.0.0.1:1/v1";
  r.llm.timeout_s = 2;
  const QueryParse p = ParseQuery(r);
  ASSERT_TRUE(p.relational);
  EXPECT_EQ(p.parser, QueryParser::kBuiltIn);
  EXPECT_NE(p.warning.find("LLM parse failed"), std::string::npos) << p.warning;
  r.text = "sofa";  // neither parser reads it: a plain text, said so
  const QueryParse plain = ParseQuery(r);
  EXPECT_FALSE(plain.relational);
  EXPECT_NE(plain.warning.find("treated as a plain text query"), std::string::npos) << plain.warning;
}

TEST(AnswerQuery, InvalidRequestsNameTheField) {
  const TopologicalMap map = Map();
  testing::FakeTextEncoder e = Encoder();
  auto message = [&](const QueryRequest& r) {
    try {
      AnswerQuery(map, e, nullptr, r);
    } catch (const Error& err) {
      return std::string(err.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(Request("")), "query: text must not be empty");
  QueryRequest top = Request("chair");
  top.top = 0;
  EXPECT_EQ(message(top), "query: top must be >= 1, got 0");
  QueryRequest candidates = Request("chair");
  candidates.candidates = 0;
  EXPECT_EQ(message(candidates), "query: candidates must be >= 1, got 0");
  QueryRequest llm = Request("the closest chair to the window");
  llm.llm.url = "not a url";
  EXPECT_THROW(ParseQuery(llm), Error);
  EXPECT_TRUE(e.calls.empty());
}

}  // namespace
}  // namespace robohop
