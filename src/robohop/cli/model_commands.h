// Model commands of the robohop CLI: open-vocabulary map queries
// with CLIP (plain and relational), text endpoints of `plan`, and the CLIP
// tokenizer. Typed command structs + Run*/Format* as in commands.h.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "robohop/cli/commands.h"
#include "robohop/mapping/map_clip.h"
#include "robohop/queries/text_encoder.h"

namespace robohop::cli {

// robohop query MAP TEXT: a plain text ranks the map's nodes by CLIP
// text-image cosine ("kind": "text", "results": [{rank, node, frame,
// segment, score, x, y, bbox, area, image}]); a relational sentence ("the
// closest seat to the coffee shop") is parsed into target and reference
// (built-in parser, or --llm with a fallback to it), takes the top-3 nodes of
// each and picks the target of the pair joined by the shortest path
// ("kind": "relational", "parser", "target", "reference",
// "target_candidates", "reference_candidates", "chosen", "path"). Nodes the
// map flagged as stuff (map --flag-stuff) are skipped unless include_stuff.
// Throws robohop::Error when the map has no CLIP vectors (naming the map and
// --clip-model), the CLIP model's width differs from the map's, ...
struct QueryCommand {
  std::string map;
  std::string text;
  int top = 5;                  // plain queries: results shown, >= 1
  int candidates = 3;           // relational: candidates per side, >= 1
  std::string clip_model;       // "" = the one recorded in the map
  std::string device = "cpu";
  std::string llm_url;          // "" = built-in parser only
  std::string llm_model = "gpt-4o-mini";
  double llm_timeout_s = 20;
  bool plain = false;           // never parse as relational
  bool include_stuff = false;
  std::string draw_path;        // PNG of the matched segments
};
Json RunQuery(const QueryCommand& command);
// RunQuery's JSON for a map already loaded with its CLIP context (the
// viewer's /api/query); ignores command.map except to name it, and
// draw_path. Throws as RunQuery.
Json AnswerQuery(const TopologicalMap& map, const MapClip& clip, const QueryCommand& command);
std::string FormatQuery(const Json& result);

// robohop tokenize: CLIP BPE ids (start and end tokens included, no padding)
// of each text. vocab: the bpe_simple_vocab_16e6.txt.gz file, or taken from
// a CLIP model folder.
struct TokenizeCommand {
  std::vector<std::string> texts;
  std::string vocab;
  std::string clip_model;
};
Json RunTokenize(const TokenizeCommand& command);
std::string FormatTokenize(const Json& result);  // one line of ids per text

// Resolves --from-text/--to-text of `ends` into node ids (the best CLIP match,
// skipping flagged stuff); *matches (when non-null) gets {"from": {...},
// "to": {...}} for the resolved sides. Returns `ends` unchanged without texts.
PlanEndpoints ResolveTextEndpoints(const TopologicalMap& map, const std::string& map_path,
                                   const PlanEndpoints& ends, Json* matches);

}  // namespace robohop::cli
