// Fuzzes CLIP's BPE tokenizer (cleaning, ICU lower-casing and splitting,
// byte-level BPE) with arbitrary text. Uses CLIP's real vocabulary when
// ROBOHOP_CLIP_VOCAB or ../shared has it, else a small merge list.
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>

#include "fuzz_input.h"
#include "robohop/text/clip_tokenizer.h"

namespace {

std::unique_ptr<robohop::text::ClipTokenizer> MakeTokenizer() {
  const char* env = std::getenv("ROBOHOP_CLIP_VOCAB");
  const std::string shared = std::string(ROBOHOP_SOURCE_DIR) +
                             "/../shared/models/clip/bpe_simple_vocab_16e6.txt.gz";
  for (const std::string& path : {env ? std::string(env) : std::string(), shared}) {
    if (!path.empty() && std::ifstream(path).good()) {
      return std::make_unique<robohop::text::ClipTokenizer>(
          robohop::text::ClipTokenizer::FromVocabFile(path));
    }
  }
  return std::make_unique<robohop::text::ClipTokenizer>(robohop::text::ClipTokenizer::FromMerges(
      {{"t", "h"}, {"th", "e</w>"}, {"s", "o"}, {"so", "f"}, {"sof", "a</w>"}, {"c", "h"},
       {"a", "i"}, {"ai", "r</w>"}, {"ch", "air</w>"}, {"e", "r</w>"}, {"i", "n"}}));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto tokenizer = MakeTokenizer();
  const std::string text(reinterpret_cast<const char*>(data), size);
  robohop::fuzz::ExpectOnlyRobohopErrors([&] {
    const std::vector<int> ids = tokenizer->Encode(text);
    for (int id : ids) {
      if (id < 0 || id >= tokenizer->VocabSize()) __builtin_trap();
    }
    // Decoding what was encoded never fails (every id is in the vocabulary).
    tokenizer->Decode(ids);
    const std::vector<int> padded = tokenizer->Tokenize(text, 77);
    if (padded.size() != 77 || padded.front() != tokenizer->StartToken()) __builtin_trap();
  });
  return 0;
}
