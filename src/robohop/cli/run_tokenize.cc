// robohop tokenize.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "robohop/cli/model_commands.h"
#include "robohop/core/error.h"
#include "robohop/models/model_folder.h"
#include "robohop/text/clip_tokenizer.h"

namespace robohop::cli {

TokenizeReport RunTokenize(const TokenizeCommand& c) {
  Require(!c.texts.empty(), "tokenize: give at least one TEXT");
  RequireUsage(c.vocab.empty() != c.clip_model.empty(), "tokenize: give exactly one of --vocab and --clip-model");
  const std::string vocab = c.vocab.empty() ? models::OpenModelFolder(c.clip_model, "clip").File("vocab") : c.vocab;
  const text::ClipTokenizer tokenizer = text::ClipTokenizer::FromVocabFile(vocab);
  TokenizeReport out;
  out.vocab = vocab;
  for (const std::string& t : c.texts) {
    std::vector<int> ids = {tokenizer.StartToken()};
    for (int id : tokenizer.Encode(t)) ids.push_back(id);
    ids.push_back(tokenizer.EndToken());
    out.texts.push_back({t, std::move(ids)});
  }
  return out;
}

Json ResultJson(const TokenizeReport& r) {
  Json texts = Json::array();
  for (const TokenizedText& t : r.texts) texts.push_back({{"text", t.text}, {"ids", t.ids}});
  Json out;
  out["vocab"] = r.vocab;
  out["texts"] = texts;
  return out;
}

std::string FormatTokenize(const TokenizeReport& r) {
  std::string out;
  for (const TokenizedText& t : r.texts) out += fmt::format("{}\n", fmt::join(t.ids, " "));
  return out;
}

}  // namespace robohop::cli
