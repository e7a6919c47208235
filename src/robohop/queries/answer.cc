#include "robohop/queries/answer.h"

#include "robohop/core/error.h"
#include "robohop/llm/llm_parser.h"
#include "robohop/planning/planner.h"

namespace robohop {

bool QueryRequest::IsValid(std::string* error) const {
  if (text.empty()) {
    if (error) *error = "text must not be empty";
    return false;
  }
  return fields::CheckRanges(*this, error);
}

namespace {

void RequireValid(const QueryRequest& request) {
  std::string error;
  if (!request.IsValid(&error)) throw Error("query: " + error);
}

}  // namespace

QueryParse ParseQuery(const QueryRequest& request) {
  RequireValid(request);
  QueryParse p;
  if (request.plain) return p;
  if (request.llm.url.empty()) {
    p.relational = ParseRelational(request.text);
    return p;
  }
  const LlmRelationalParser parser(request.llm);
  auto fallback = [](const std::string& s) -> std::optional<LlmRelationalParse> {
    const auto q = ParseRelational(s);
    if (!q) return std::nullopt;
    return LlmRelationalParse{q->target, q->reference};
  };
  try {
    const LlmRelationalParse r = ParseWithFallback(parser, request.text, fallback, &p.warning);
    p.relational = RelationalQuery{r.target, r.reference};
    p.parser = p.warning.empty() ? QueryParser::kLlm : QueryParser::kBuiltIn;
  } catch (const Error& e) {
    p.warning = std::string(e.what()) + "; treated as a plain text query";
  }
  return p;
}

std::vector<std::string> QueryTexts(const QueryRequest& request, const QueryParse& parse) {
  if (!parse.relational) return {request.text};
  return {parse.relational->target, parse.relational->reference};
}

QueryAnswer AnswerQuery(const TopologicalMap& map, TextEncoder& encoder, const std::vector<bool>* exclude,
                        const QueryRequest& request, const QueryParse& parse,
                        const localization::RetrievalIndex* clip_index) {
  RequireValid(request);
  QueryAnswer a;
  a.query = request.text;
  a.warning = parse.warning;
  const Matrix e = encoder.Encode(QueryTexts(request, parse));
  if (!parse.relational) {
    Require(e.rows() == 1, "text encoder returned " + std::to_string(e.rows()) + " rows for 1 text");
    a.kind = QueryKind::kText;
    a.results = RankNodes(map, e.row(0).transpose(), request.top, exclude, clip_index);
    return a;
  }
  Require(e.rows() == 2, "text encoder returned " + std::to_string(e.rows()) + " rows for 2 texts");
  a.kind = QueryKind::kRelational;
  a.parser = parse.parser;
  a.relational = *parse.relational;
  const Planner planner(map, PlanMode::kIntraDt);
  a.search = SelectRelational(map, planner, e.row(0).transpose(), e.row(1).transpose(), request.candidates, exclude,
                              clip_index);
  return a;
}

QueryAnswer AnswerQuery(const TopologicalMap& map, TextEncoder& encoder, const std::vector<bool>* exclude,
                        const QueryRequest& request, const localization::RetrievalIndex* clip_index) {
  return AnswerQuery(map, encoder, exclude, request, ParseQuery(request), clip_index);
}

}  // namespace robohop
