// Answering a map query, once for every front end (`robohop query`, the
// viewer's /api/query, Python's robohop.query): the text is parsed (plain,
// the built-in relational parser, or an LLM with a fallback to it), then
// either ranked against the map's CLIP vectors (RankNodes) or searched as
// "the closest <target> to <reference>" (SelectRelational). The result is
// typed; report::QueryJson writes its JSON (`query --json`).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "robohop/core/fields.h"
#include "robohop/core/map.h"
#include "robohop/llm/llm_parser.h"
#include "robohop/queries/relational.h"
#include "robohop/queries/text_encoder.h"
#include "robohop/queries/text_query.h"

namespace robohop {

// A plain text ranked against the map, or a relational target search.
enum class QueryKind { kText, kRelational };
inline constexpr fields::EnumName<QueryKind> kQueryKindNames[] = {{QueryKind::kText, "text"},
                                                                  {QueryKind::kRelational, "relational"}};
constexpr std::span<const fields::EnumName<QueryKind>> EnumNames(QueryKind) { return kQueryKindNames; }

// Which parser read a relational query.
enum class QueryParser { kBuiltIn, kLlm };
inline constexpr fields::EnumName<QueryParser> kQueryParserNames[] = {{QueryParser::kBuiltIn, "built-in"},
                                                                      {QueryParser::kLlm, "llm"}};
constexpr std::span<const fields::EnumName<QueryParser>> EnumNames(QueryParser) { return kQueryParserNames; }

struct QueryRequest {
  std::string text;             // the query, not empty
  int top = 5;                  // plain queries: results, >= 1
  int candidates = 3;           // relational: candidates per side, >= 1
  bool plain = false;           // never parse as relational
  // The LLM parser of relational queries (llm/llm_parser.h): url "" = the
  // built-in parser only; names llm.url, llm.model, llm.timeout_s, ...
  LlmOptions llm;

  template <class V>
  void Describe(V& v) {
    v(top, {.name = "top", .range = fields::AtLeast(1), .doc = "plain queries: how many nodes, best first"});
    v(candidates, {.name = "candidates", .range = fields::AtLeast(1),
                   .doc = "relational queries: CLIP candidates of the target and of the reference"});
    v(plain, {.name = "plain", .doc = "never parse the text as a relational query"});
    v.Group("llm", llm);
  }
  // False with *error naming the field (text, top, candidates, ...).
  bool IsValid(std::string* error) const;
};

// How the text was read: a relational query (target, reference) or none
// (a plain text). `warning` says why an LLM parse fell back ("" none).
struct QueryParse {
  std::optional<RelationalQuery> relational;
  QueryParser parser = QueryParser::kBuiltIn;
  std::string warning;
};

// Plain when request.plain; else ParseRelational, or (llm_url set) the LLM
// parser falling back to ParseRelational with a warning, and to a plain text
// with a warning when neither parses it. Throws robohop::Error for an invalid
// request or invalid LLM options (never for an unreachable LLM).
QueryParse ParseQuery(const QueryRequest& request);

struct QueryAnswer {
  // Echoed as the front end names them: the map (`query MAP`) and the CLIP
  // model folder ("" when the caller brings its own encoder, e.g. Python).
  std::string map;
  std::string clip_model;
  std::string query;  // request.text
  QueryKind kind = QueryKind::kText;
  QueryParser parser = QueryParser::kBuiltIn;  // relational only
  std::string warning;                        // "" none
  std::vector<NodeScore> results;             // text: RankNodes, best first
  RelationalQuery relational;                 // relational: target, reference
  RelationalResult search;                    // relational: SelectRelational's result
};

// Answers `request` (parsed as `parse`) on `map` with `encoder` (one Encode
// call: the text, or target and reference together), skipping nodes with
// (*exclude)[i] (e.g. MapClip::stuff; null = none). Relational searches plan
// with an intra-dt Planner on `map`. Throws robohop::Error for an invalid
// request, a map without CLIP vectors, an encoder of another width.
// `clip_index`: the index of the map's CLIP rows the ranking searches
// (RankNodes), none: every node.
QueryAnswer AnswerQuery(const TopologicalMap& map, TextEncoder& encoder, const std::vector<bool>* exclude,
                        const QueryRequest& request, const QueryParse& parse,
                        const localization::RetrievalIndex* clip_index = nullptr);
// ParseQuery(request), then the above.
QueryAnswer AnswerQuery(const TopologicalMap& map, TextEncoder& encoder, const std::vector<bool>* exclude,
                        const QueryRequest& request, const localization::RetrievalIndex* clip_index = nullptr);

// The texts AnswerQuery encodes for `parse` of `request`, in order (so a
// caller can encode them beforehand, e.g. Python outside its locks).
std::vector<std::string> QueryTexts(const QueryRequest& request, const QueryParse& parse);

}  // namespace robohop
