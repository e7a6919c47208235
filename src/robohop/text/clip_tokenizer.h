// CLIP's byte-level BPE tokenizer (OpenAI CLIP simple_tokenizer.py),
// reimplemented in C++. Text is cleaned, lower-cased and split by CLIP's rules
// with Unicode data from ICU (text/unicode.h): Python's str.lower() (full case
// mapping, Final_Sigma) of the whole cleaned text, and the \p{L}/\p{N}/\s
// classes of its IGNORECASE split pattern. Differences from the Python
// original: ftfy is not applied, and html.unescape covers only &amp; &lt;
// &gt; &quot; &apos; and numeric entities (without Python's Windows-1252
// remapping of &#128;..&#159; and removal of invalid code points).
#pragma once

#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace robohop::text {

class ClipTokenizer {
 public:
  // Loads CLIP's bpe_simple_vocab_16e6.txt.gz. Throws robohop::Error naming
  // the file when it is missing, not gzip, or malformed (too few merges,
  // a merge line that is not "a b").
  static ClipTokenizer FromVocabFile(const std::string& bpe_gz_path);

  // Builds a tokenizer from an explicit merge list (rank = position). The
  // vocabulary is the 256 byte symbols, the same with "</w>", each merge's
  // concatenation, then <|startoftext|> and <|endoftext|>. For tests.
  static ClipTokenizer FromMerges(const std::vector<std::pair<std::string, std::string>>& merges);

  // BPE token ids of `text` (cleaned, lower-cased), without start/end tokens.
  std::vector<int> Encode(const std::string& text) const;

  // start + Encode(text) + end, truncated to context_length (the end token is
  // kept last) and zero-padded to context_length. Throws robohop::Error when
  // context_length < 2.
  std::vector<int> Tokenize(const std::string& text, int context_length = 77) const;

  // Inverse of Encode: "</w>" becomes a space (so words come back followed by
  // a space, as in CLIP). Throws robohop::Error on an id outside the vocab.
  std::string Decode(const std::vector<int>& tokens) const;

  int VocabSize() const { return static_cast<int>(decoder_.size()); }
  int StartToken() const { return start_token_; }
  int EndToken() const { return end_token_; }

 private:
  ClipTokenizer() = default;
  void AppendBpe(const std::string& token, std::vector<int>* out) const;

  std::unordered_map<std::string, int> encoder_;
  std::vector<std::string> decoder_;
  std::unordered_map<std::string, int> bpe_ranks_;  // key: "a b"
  int start_token_ = 0;
  int end_token_ = 0;
};

}  // namespace robohop::text
