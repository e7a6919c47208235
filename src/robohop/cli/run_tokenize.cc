// robohop tokenize.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "robohop/cli/model_commands.h"
#include "robohop/core/error.h"
#include "robohop/models/model_folder.h"
#include "robohop/text/clip_tokenizer.h"

namespace robohop::cli {

Json RunTokenize(const TokenizeCommand& c) {
  Require(!c.texts.empty(), "tokenize: give at least one TEXT");
  RequireUsage(c.vocab.empty() != c.clip_model.empty(), "tokenize: give exactly one of --vocab and --clip-model");
  const std::string vocab = c.vocab.empty() ? models::OpenModelFolder(c.clip_model, "clip").File("vocab") : c.vocab;
  const text::ClipTokenizer tokenizer = text::ClipTokenizer::FromVocabFile(vocab);
  Json out;
  out["vocab"] = vocab;
  Json texts = Json::array();
  for (const std::string& t : c.texts) {
    std::vector<int> ids = {tokenizer.StartToken()};
    for (int id : tokenizer.Encode(t)) ids.push_back(id);
    ids.push_back(tokenizer.EndToken());
    texts.push_back({{"text", t}, {"ids", ids}});
  }
  out["texts"] = texts;
  return out;
}

std::string FormatTokenize(const Json& r) {
  std::string out;
  for (const auto& t : r["texts"]) {
    out += fmt::format("{}\n", fmt::join(t["ids"].get<std::vector<int>>(), " "));
  }
  return out;
}

}  // namespace robohop::cli
