// Model commands of the robohop CLI: open-vocabulary map queries
// with CLIP (plain and relational), text endpoints of `plan`, and the CLIP
// tokenizer. Typed command structs + Run*/Format* as in commands.h.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "robohop/cli/commands.h"
#include "robohop/mapping/map_clip.h"
#include "robohop/queries/answer.h"
#include "robohop/queries/text_encoder.h"

namespace robohop::cli {

// robohop query MAP TEXT: the library's query answerer (queries/answer.h:
// plain text ranked by CLIP text-image cosine, or a relational sentence, "the
// closest seat to the coffee shop", parsed by the built-in parser or --llm
// with a fallback to it and searched as target near reference) on the map's
// CLIP text encoder (OpenMapClip; nodes the map flagged as stuff skipped
// unless include_stuff), its JSON written by report::QueryJson. The request
// fields (text, top, candidates, plain, llm.*) are QueryRequest's. Throws
// robohop::Error when the map has no CLIP vectors (naming the map and
// --clip-model), the CLIP model's width differs from the map's, ...
struct QueryCommand : QueryRequest {
  std::string map;
  std::string clip_model;       // "" = the one recorded in the map
  Device device = Device::kCpu;
  bool include_stuff = false;
  std::string draw_path;        // PNG of the matched segments
  localization::IndexOptions index;  // the CLIP rows' index (--index, --nprobe, ...; issue 28)
};
// What `robohop query` answered, typed: the library's answer (its map and
// clip_model as the command named them) on the map it was computed on.
struct QueryReport {
  std::shared_ptr<const TopologicalMap> graph;  // the map (the answer's node ids)
  QueryAnswer answer;
  std::string figure;  // the PNG drawn ("" none)
};
QueryReport RunQuery(const QueryCommand& command);
// report::QueryJson (as the viewer's /api/query and Python's to_dict()),
// with "figure" when one was drawn.
Json ResultJson(const QueryReport& report);
std::string FormatQuery(const QueryReport& report);

// robohop tokenize: CLIP BPE ids (start and end tokens included, no padding)
// of each text. vocab: the bpe_simple_vocab_16e6.txt.gz file, or taken from
// a CLIP model folder.
struct TokenizeCommand {
  std::vector<std::string> texts;
  std::string vocab;
  std::string clip_model;
};
// One text's ids.
struct TokenizedText {
  std::string text;
  std::vector<int> ids;  // start token, the text's tokens, end token
};
// What `robohop tokenize` computed, typed.
struct TokenizeReport {
  std::string vocab;  // the vocabulary file used
  std::vector<TokenizedText> texts;  // in the order given
};
TokenizeReport RunTokenize(const TokenizeCommand& command);
// {"vocab", "texts": [{"text", "ids"}]}.
Json ResultJson(const TokenizeReport& report);
std::string FormatTokenize(const TokenizeReport& report);  // one line of ids per text

// Resolves --from-text/--to-text of `ends` into node ids (the best CLIP match,
// skipping flagged stuff); *matches (when non-null) gets {"from": {...},
// "to": {...}} for the resolved sides. Returns `ends` unchanged without texts.
PlanEndpoints ResolveTextEndpoints(const TopologicalMap& map, const std::string& map_path,
                                   const PlanEndpoints& ends, Json* matches);

}  // namespace robohop::cli
