#include "robohop/text/clip_tokenizer.h"

#include <zlib.h>

#include <array>
#include <cctype>
#include <climits>
#include <cstdint>
#include <filesystem>

#include "robohop/core/error.h"
#include "robohop/text/unicode.h"

namespace robohop::text {
namespace {

constexpr const char* kStartText = "<|startoftext|>";
constexpr const char* kEndText = "<|endoftext|>";
// CLIP: merges = lines[1 : 49152 - 256 - 2 + 1]
constexpr int kNumMerges = 49152 - 256 - 2 + 1 - 1;

void AppendUtf8(char32_t cp, std::string* out) {
  if (cp < 0x80) {
    out->push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

// Decodes UTF-8 into code points; an invalid byte becomes U+FFFD.
std::vector<char32_t> DecodeUtf8(const std::string& s) {
  std::vector<char32_t> cps;
  cps.reserve(s.size());
  size_t i = 0;
  while (i < s.size()) {
    const auto b = static_cast<unsigned char>(s[i]);
    int len = 0;
    char32_t cp = 0;
    if (b < 0x80) { len = 1; cp = b; }
    else if ((b & 0xE0) == 0xC0) { len = 2; cp = b & 0x1F; }
    else if ((b & 0xF0) == 0xE0) { len = 3; cp = b & 0x0F; }
    else if ((b & 0xF8) == 0xF0) { len = 4; cp = b & 0x07; }
    bool ok = len > 0 && i + len <= s.size();
    for (int k = 1; ok && k < len; ++k) {
      const auto c = static_cast<unsigned char>(s[i + k]);
      if ((c & 0xC0) != 0x80) ok = false;
      else cp = (cp << 6) | (c & 0x3F);
    }
    if (!ok) { cps.push_back(0xFFFD); ++i; continue; }
    cps.push_back(cp);
    i += len;
  }
  return cps;
}

std::string EncodeUtf8(const std::u32string& cps) {
  std::string s;
  for (char32_t cp : cps) AppendUtf8(cp, &s);
  return s;
}

// Bytes that bytes_to_unicode maps to themselves.
bool IsPrintableByte(int b) {
  return (b >= '!' && b <= '~') || (b >= 0xA1 && b <= 0xAC) || (b >= 0xAE && b <= 0xFF);
}

// GPT-2 bytes_to_unicode: byte -> UTF-8 of its stand-in character.
const std::array<std::string, 256>& ByteEncoder() {
  static const std::array<std::string, 256> table = [] {
    std::array<std::string, 256> t;
    int n = 0;
    for (int b = 0; b < 256; ++b) {
      const char32_t cp = IsPrintableByte(b) ? static_cast<char32_t>(b) : static_cast<char32_t>(256 + n++);
      AppendUtf8(cp, &t[b]);
    }
    return t;
  }();
  return table;
}

// The bytes in CLIP's vocabulary order (dict order of bytes_to_unicode): the
// printable ranges first, then the remaining bytes ascending.
const std::array<int, 256>& VocabByteOrder() {
  static const std::array<int, 256> order = [] {
    std::array<int, 256> o{};
    int k = 0;
    for (int b = 0; b < 256; ++b) if (IsPrintableByte(b)) o[k++] = b;
    for (int b = 0; b < 256; ++b) if (!IsPrintableByte(b)) o[k++] = b;
    return o;
  }();
  return order;
}

const std::unordered_map<char32_t, unsigned char>& ByteDecoder() {
  static const std::unordered_map<char32_t, unsigned char> table = [] {
    std::unordered_map<char32_t, unsigned char> t;
    for (int b = 0; b < 256; ++b) t[DecodeUtf8(ByteEncoder()[b])[0]] = static_cast<unsigned char>(b);
    return t;
  }();
  return table;
}

// html.unescape restricted to &amp; &lt; &gt; &quot; &#39; &apos; and numeric
// entities (&#NN; &#xHH;, the ';' optional as in Python).
std::string HtmlUnescape(const std::string& s) {
  static const std::pair<const char*, const char*> kNamed[] = {
      {"&amp;", "&"}, {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&apos;", "'"}};
  std::string out;
  size_t i = 0;
  while (i < s.size()) {
    if (s[i] != '&') { out.push_back(s[i++]); continue; }
    bool done = false;
    for (const auto& [name, repl] : kNamed) {
      if (s.compare(i, std::char_traits<char>::length(name), name) == 0) {
        out += repl;
        i += std::char_traits<char>::length(name);
        done = true;
        break;
      }
    }
    if (done) continue;
    if (i + 2 < s.size() && s[i + 1] == '#') {
      size_t j = i + 2;
      const bool hex = s[j] == 'x' || s[j] == 'X';
      if (hex) ++j;
      const size_t start = j;
      uint64_t value = 0;
      while (j < s.size() && j - start < 8 &&
             (hex ? std::isxdigit(static_cast<unsigned char>(s[j])) : std::isdigit(static_cast<unsigned char>(s[j])))) {
        const char c = s[j];
        const int digit = std::isdigit(static_cast<unsigned char>(c)) ? c - '0' : std::tolower(static_cast<unsigned char>(c)) - 'a' + 10;
        value = value * (hex ? 16 : 10) + digit;
        ++j;
      }
      if (j > start) {
        if (j < s.size() && s[j] == ';') ++j;
        char32_t cp = static_cast<char32_t>(value);
        if (value == 0 || value > 0x10FFFF || (value >= 0xD800 && value <= 0xDFFF)) cp = 0xFFFD;
        AppendUtf8(cp, &out);
        i = j;
        continue;
      }
    }
    out.push_back(s[i++]);
  }
  return out;
}

// Removes str.isspace() code points from both ends, as str.strip().
std::u32string Strip(std::u32string s) {
  size_t begin = 0, end = s.size();
  while (begin < end && IsPythonSpace(s[begin])) ++begin;
  while (end > begin && IsPythonSpace(s[end - 1])) --end;
  return s.substr(begin, end - begin);
}

// CLIP: whitespace_clean(basic_clean(text)).lower(), without ftfy: html
// unescaped twice, strip(), regex '\s+' -> ' ', strip(), then str.lower() of
// the whole string (Final_Sigma depends on the neighbouring code points).
std::u32string CleanText(const std::string& text) {
  const std::vector<char32_t> cps = DecodeUtf8(HtmlUnescape(HtmlUnescape(text)));
  const std::u32string stripped = Strip(std::u32string(cps.begin(), cps.end()));
  std::u32string collapsed;
  collapsed.reserve(stripped.size());
  bool in_space = false;
  for (char32_t c : stripped) {
    const bool space = IsRegexSpace(c);
    if (!space) collapsed.push_back(c);
    else if (!in_space) collapsed.push_back(' ');
    in_space = space;
  }
  return ToLowerFull(Strip(std::move(collapsed)));
}

// Whether `lit` (lower-case ASCII) matches at cps[i] under IGNORECASE.
bool MatchAt(const std::u32string& cps, size_t i, const char* lit) {
  for (size_t k = 0; lit[k] != '\0'; ++k) {
    if (i + k >= cps.size() || SimpleCaseFold(cps[i + k]) != static_cast<char32_t>(lit[k])) return false;
  }
  return true;
}

// CLIP's findall over (IGNORECASE)
// <\|startoftext\|>|<\|endoftext\|>|'s|'t|'re|'ve|'m|'ll|'d|[\p{L}]+|[\p{N}]|[^\s\p{L}\p{N}]+
std::vector<std::string> SplitWords(const std::u32string& cps) {
  static const char* kLiterals[] = {kStartText, kEndText, "'s", "'t", "'re", "'ve", "'m", "'ll", "'d"};
  std::vector<SplitClass> cls(cps.size());
  for (size_t i = 0; i < cps.size(); ++i) cls[i] = ClassifyForSplit(cps[i]);
  std::vector<std::string> words;
  size_t i = 0;
  while (i < cps.size()) {
    size_t end = i;
    for (const char* lit : kLiterals) {
      if (MatchAt(cps, i, lit)) { end = i + std::char_traits<char>::length(lit); break; }
    }
    if (end == i) {
      if (cls[i] == SplitClass::kNumber) {
        end = i + 1;
      } else if (cls[i] == SplitClass::kLetter || cls[i] == SplitClass::kOther) {
        while (end < cps.size() && cls[end] == cls[i]) ++end;
      }
    }
    if (end == i) { ++i; continue; }  // \s, or no alternative matches
    words.push_back(EncodeUtf8(cps.substr(i, end - i)));
    i = end;
  }
  return words;
}

}  // namespace

ClipTokenizer ClipTokenizer::FromMerges(const std::vector<std::pair<std::string, std::string>>& merges) {
  ClipTokenizer t;
  const auto& bytes = ByteEncoder();
  auto add = [&t](const std::string& tok) {
    t.encoder_[tok] = static_cast<int>(t.decoder_.size());
    t.decoder_.push_back(tok);
  };
  for (int b : VocabByteOrder()) add(bytes[b]);
  for (int b : VocabByteOrder()) add(bytes[b] + "</w>");
  for (size_t r = 0; r < merges.size(); ++r) {
    add(merges[r].first + merges[r].second);
    t.bpe_ranks_.emplace(merges[r].first + " " + merges[r].second, static_cast<int>(r));
  }
  t.start_token_ = static_cast<int>(t.decoder_.size());
  add(kStartText);
  t.end_token_ = static_cast<int>(t.decoder_.size());
  add(kEndText);
  return t;
}

ClipTokenizer ClipTokenizer::FromVocabFile(const std::string& path) {
  const std::string where = "CLIP BPE vocab '" + path + "'";
  Require(std::filesystem::is_regular_file(path), where + ": file not found");
  gzFile gz = gzopen(path.c_str(), "rb");
  Require(gz != nullptr, where + ": cannot open");
  std::string data;
  std::array<char, 1 << 16> buf;
  int n = 0;
  while ((n = gzread(gz, buf.data(), static_cast<unsigned>(buf.size()))) > 0) data.append(buf.data(), n);
  int errnum = Z_OK;
  const char* msg = gzerror(gz, &errnum);
  const std::string err = msg ? msg : "";
  const bool direct = gzdirect(gz) != 0;
  gzclose(gz);
  Require(!direct, where + ": not a gzip file");
  Require(n == 0 && (errnum == Z_OK || errnum == Z_BUF_ERROR) && err.empty(),
          where + ": corrupt gzip data (" + err + ")");

  std::vector<std::pair<std::string, std::string>> merges;
  merges.reserve(kNumMerges);
  size_t pos = data.find('\n');  // skip the version header line
  Require(pos != std::string::npos, where + ": malformed (no header line)");
  ++pos;
  int line_no = 1;
  while (static_cast<int>(merges.size()) < kNumMerges && pos < data.size()) {
    size_t eol = data.find('\n', pos);
    if (eol == std::string::npos) eol = data.size();
    std::string line = data.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    ++line_no;
    const size_t sp = line.find(' ');
    Require(sp != std::string::npos && sp > 0 && sp + 1 < line.size() && line.find(' ', sp + 1) == std::string::npos,
            where + ": malformed merge on line " + std::to_string(line_no) + ": '" + line.substr(0, 60) + "'");
    merges.emplace_back(line.substr(0, sp), line.substr(sp + 1));
    pos = eol + 1;
  }
  Require(static_cast<int>(merges.size()) == kNumMerges,
          where + ": malformed (" + std::to_string(merges.size()) + " merges, expected " +
              std::to_string(kNumMerges) + ")");
  return FromMerges(merges);
}

void ClipTokenizer::AppendBpe(const std::string& token, std::vector<int>* out) const {
  if (token == kStartText) { out->push_back(start_token_); return; }
  if (token == kEndText) { out->push_back(end_token_); return; }
  const auto& bytes = ByteEncoder();
  std::vector<std::string> word;
  word.reserve(token.size());
  for (unsigned char b : token) word.push_back(bytes[b]);
  if (word.empty()) return;
  word.back() += "</w>";
  while (word.size() > 1) {
    int best_rank = INT_MAX;
    size_t best = 0;
    for (size_t i = 0; i + 1 < word.size(); ++i) {
      const auto it = bpe_ranks_.find(word[i] + " " + word[i + 1]);
      if (it != bpe_ranks_.end() && it->second < best_rank) { best_rank = it->second; best = i; }
    }
    if (best_rank == INT_MAX) break;
    const std::string first = word[best];
    const std::string second = word[best + 1];
    std::vector<std::string> merged;
    merged.reserve(word.size());
    for (size_t i = 0; i < word.size();) {
      if (i + 1 < word.size() && word[i] == first && word[i + 1] == second) {
        merged.push_back(first + second);
        i += 2;
      } else {
        merged.push_back(word[i]);
        ++i;
      }
    }
    word = std::move(merged);
  }
  for (const auto& sym : word) {
    const auto it = encoder_.find(sym);
    // Every symbol is a byte symbol or a merge result, so it is in the vocab.
    if (it != encoder_.end()) out->push_back(it->second);
  }
}

std::vector<int> ClipTokenizer::Encode(const std::string& text) const {
  std::vector<int> ids;
  for (const auto& w : SplitWords(CleanText(text))) AppendBpe(w, &ids);
  return ids;
}

std::vector<int> ClipTokenizer::Tokenize(const std::string& text, int context_length) const {
  Require(context_length >= 2, "ClipTokenizer::Tokenize: context_length must be >= 2, got " +
                                   std::to_string(context_length));
  std::vector<int> ids;
  ids.reserve(context_length);
  ids.push_back(start_token_);
  const std::vector<int> body = Encode(text);
  ids.insert(ids.end(), body.begin(), body.end());
  ids.push_back(end_token_);
  if (static_cast<int>(ids.size()) > context_length) {
    ids.resize(context_length);
    ids.back() = end_token_;
  }
  ids.resize(context_length, 0);
  return ids;
}

std::string ClipTokenizer::Decode(const std::vector<int>& tokens) const {
  std::string joined;
  for (int id : tokens) {
    Require(id >= 0 && id < VocabSize(), "ClipTokenizer::Decode: token id " + std::to_string(id) +
                                             " outside the vocabulary (size " + std::to_string(VocabSize()) + ")");
    joined += decoder_[id];
  }
  const auto& dec = ByteDecoder();
  std::string raw;
  for (char32_t cp : DecodeUtf8(joined)) {
    const auto it = dec.find(cp);
    if (it != dec.end()) raw.push_back(static_cast<char>(it->second));
  }
  std::string out;
  for (size_t i = 0; i < raw.size();) {
    if (raw.compare(i, 4, "</w>") == 0) { out.push_back(' '); i += 4; }
    else out.push_back(raw[i++]);
  }
  return out;
}

}  // namespace robohop::text
