#include "robohop/text/clip_tokenizer.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "robohop/core/error.h"
#include "robohop/testing/testing.h"
#include "robohop/text/clip_reference_runner.h"

namespace robohop::text {
namespace {

std::string VocabPath(const std::string& shared) {
  return shared + "/models/clip/bpe_simple_vocab_16e6.txt.gz";
}

std::vector<int> Padded(std::vector<int> ids, size_t n = 77) {
  ids.resize(n, 0);
  return ids;
}

void WriteGz(const std::string& path, const std::string& content) {
  gzFile gz = gzopen(path.c_str(), "wb");
  ASSERT_NE(gz, nullptr);
  ASSERT_EQ(gzwrite(gz, content.data(), static_cast<unsigned>(content.size())), static_cast<int>(content.size()));
  gzclose(gz);
}

// Expects FromVocabFile(path) to throw an Error whose message names path and
// contains `what`.
void ExpectLoadError(const std::string& path, const std::string& what) {
  try {
    ClipTokenizer::FromVocabFile(path);
    FAIL() << "no error for " << path;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

// Byte symbols: 'a' is vocab id 64 ('!' is 0), "a</w>" is 256 + 64.
constexpr int kA = 64, kB = 65, kC = 66, kD = 67, kW = 256;

TEST(ClipTokenizerToy, LowestRankMergesFirst) {
  // rank 0: b + c</w> -> 512, rank 1: a + b -> 513
  const auto t = ClipTokenizer::FromMerges({{"b", "c</w>"}, {"a", "b"}});
  EXPECT_EQ(t.VocabSize(), 512 + 2 + 2);
  EXPECT_EQ(t.StartToken(), 514);
  EXPECT_EQ(t.EndToken(), 515);
  EXPECT_EQ(t.Encode("abc"), (std::vector<int>{kA, 512}));
  EXPECT_EQ(t.Encode("abd"), (std::vector<int>{513, kW + kD}));
  EXPECT_EQ(t.Encode("ab"), (std::vector<int>{kA, kW + kB}));  // b</w> is not b
}

TEST(ClipTokenizerToy, ChainedMergesAndRepeatedPairs) {
  const auto t = ClipTokenizer::FromMerges({{"a", "b"}, {"b", "c</w>"}, {"ab", "c</w>"}});
  EXPECT_EQ(t.Encode("abc"), (std::vector<int>{514}));
  EXPECT_EQ(t.Encode("ababab"), (std::vector<int>{512, 512, kA, kW + kB}));
  EXPECT_EQ(t.Decode(t.Encode("abc ababab")), "abc ababab ");
  EXPECT_EQ(t.Tokenize("abc", 5), (std::vector<int>{515, 514, 516, 0, 0}));
  EXPECT_EQ(t.Tokenize("ababab", 3), (std::vector<int>{515, 512, 516}));
  EXPECT_THROW(t.Tokenize("abc", 1), Error);
  EXPECT_THROW(t.Decode({517}), Error);
}

TEST(ClipTokenizerToy, SplitsWordsDigitsPunctuationAndContractions) {
  const auto t = ClipTokenizer::FromMerges({});
  const int comma = kW + (',' - '!');
  // "ab,c" -> "ab" "," "c"
  EXPECT_EQ(t.Encode("AB,c"), (std::vector<int>{kA, kW + kB, comma, kW + kC}));
  // digits one per token
  const int zero = '0' - '!', one = '1' - '!';
  EXPECT_EQ(t.Encode("10"), (std::vector<int>{kW + one, kW + zero}));
  // "a's" -> "a" "'s"
  const int quote = '\'' - '!', s = 's' - '!';
  EXPECT_EQ(t.Encode("a's"), (std::vector<int>{kW + kA, quote, kW + s}));
  EXPECT_EQ(t.Encode("a&#39;s"), t.Encode("a's"));
  EXPECT_EQ(t.Encode("a &amp;amp; b"), t.Encode("a & b"));
  EXPECT_EQ(t.Encode("<|endoftext|>"), (std::vector<int>{t.EndToken()}));
  EXPECT_TRUE(t.Encode(" \t\n ").empty());
  // non-ASCII letters stay inside the word and round-trip through bytes
  EXPECT_EQ(t.Decode(t.Encode("café")), "café ");
  EXPECT_EQ(t.Encode("CAFÉ"), t.Encode("café"));
}

TEST(ClipTokenizerToy, LowerCasesLikePythonStrLower) {
  const auto t = ClipTokenizer::FromMerges({});
  EXPECT_EQ(t.Decode(t.Encode("Ｆｕｌｌｗｉｄｔｈ ｓｏｆａ")), "ｆｕｌｌｗｉｄｔｈ ｓｏｆａ ");
  // Final_Sigma looks at the whole cleaned text: sigma ends a word before a
  // space, ' or . (case-ignorable), not inside one.
  EXPECT_EQ(t.Decode(t.Encode("ΣΊΣΥΦΟΣ")), "σίσυφος ");
  EXPECT_EQ(t.Decode(t.Encode("ΟΔΥΣΣΕΥΣ\tΣΊΣΥΦΟΣ.")), "οδυσσευς σίσυφος . ");
  // U+0130 -> i + U+0307; the combining dot is not \p{L}, so it splits.
  EXPECT_EQ(t.Decode(t.Encode("İstanbul")), "i \u0307 stanbul ");
}

TEST(ClipTokenizerToy, SplitsByUnicodeClassesLikeClipsRegex) {
  const auto t = ClipTokenizer::FromMerges({});
  EXPECT_EQ(t.Decode(t.Encode("a€b ☕☕x")), "a € b ☕☕ x ");
  EXPECT_EQ(t.Decode(t.Encode("x²Ⅻ中文")), "x ² ⅻ 中文 ");  // Ⅻ is Nl with a lower case
  // U+001C..U+001F: stripped at the ends (str.strip) but not \s inside.
  EXPECT_EQ(t.Decode(t.Encode("\x1c a\x1c b \x1f")), "a \x1c b ");
  EXPECT_EQ(t.Decode(t.Encode("a\u3000\u2028 b")), "a b ");
  // IGNORECASE: the negated class rejects U+0345 (it folds to iota), so
  // findall skips it; "'s" also matches "'ſ".
  EXPECT_EQ(t.Decode(t.Encode("a\u0345b")), "a b ");
  EXPECT_EQ(t.Decode(t.Encode("it'ſ")), "it 'ſ ");
}

TEST(ClipTokenizer, PhotoOfACat) {
  ROBOHOP_REQUIRE_SHARED(shared);
  const auto t = ClipTokenizer::FromVocabFile(VocabPath(shared));
  EXPECT_EQ(t.VocabSize(), 49408);
  EXPECT_EQ(t.Tokenize("a photo of a cat"), Padded({49406, 320, 1125, 539, 320, 2368, 49407}));
  EXPECT_EQ(t.Tokenize("a diagram"), Padded({49406, 320, 22697, 49407}));
  EXPECT_EQ(t.Tokenize("A  Photo of a CAT"), t.Tokenize("a photo of a cat"));
  EXPECT_EQ(t.Tokenize("  a photo\tof\n a cat  "), t.Tokenize("a photo of a cat"));
}

TEST(ClipTokenizer, DigitsOnePerToken) {
  ROBOHOP_REQUIRE_SHARED(shared);
  const auto t = ClipTokenizer::FromVocabFile(VocabPath(shared));
  const auto ids = t.Encode("2024");
  ASSERT_EQ(ids.size(), 4u);
  EXPECT_EQ(ids[0], t.Encode("2")[0]);
  EXPECT_EQ(ids[1], t.Encode("0")[0]);
  EXPECT_EQ(ids[2], t.Encode("2")[0]);
  EXPECT_EQ(ids[3], t.Encode("4")[0]);
}

TEST(ClipTokenizer, DecodeRoundTrip) {
  ROBOHOP_REQUIRE_SHARED(shared);
  const auto t = ClipTokenizer::FromVocabFile(VocabPath(shared));
  for (const std::string s : {"a photo of a cat", "the robot drives down a long corridor",
                              "a kitchen with a table and two chairs"}) {
    EXPECT_EQ(t.Decode(t.Encode(s)), s + " ") << s;
  }
  // As in CLIP, every pre-token ends in </w>, so punctuation, contractions
  // and digits come back space-separated.
  EXPECT_EQ(t.Decode(t.Encode("turn left at the red door, then stop!")), "turn left at the red door , then stop ! ");
  EXPECT_EQ(t.Decode(t.Encode("it's 3 meters away")), "it 's 3 meters away ");
}

TEST(ClipTokenizer, TruncationKeepsEndTokenLast) {
  ROBOHOP_REQUIRE_SHARED(shared);
  const auto t = ClipTokenizer::FromVocabFile(VocabPath(shared));
  std::string longtext;
  for (int i = 0; i < 100; ++i) longtext += "cat ";
  const auto ids = t.Tokenize(longtext);
  ASSERT_EQ(ids.size(), 77u);
  EXPECT_EQ(ids.front(), 49406);
  EXPECT_EQ(ids.back(), 49407);
  EXPECT_EQ(ids[75], 2368);
  const auto short_ids = t.Tokenize(longtext, 10);
  ASSERT_EQ(short_ids.size(), 10u);
  EXPECT_EQ(short_ids[9], 49407);
}

// Issue 16: ids from CLIP's rules (str.lower(), the regex split; computed
// with clip_reference.py encode).
TEST(ClipTokenizer, FullUnicodeLowerCasing) {
  ROBOHOP_REQUIRE_SHARED(shared);
  const auto t = ClipTokenizer::FromVocabFile(VocabPath(shared));
  EXPECT_EQ(t.Encode("Ｆｕｌｌｗｉｄｔｈ ｓｏｆａ"),
            (std::vector<int>{171, 121, 228, 171, 121, 243, 171, 121, 234, 171, 121, 234, 171, 121,
                              245, 171, 121, 231, 171, 121, 226, 171, 121, 242, 171, 121, 486, 171,
                              121, 241, 171, 121, 237, 171, 121, 228, 171, 121, 479}));
  EXPECT_EQ(t.Encode("ΣΊΣΥΦΟΣ"), (std::vector<int>{139, 225, 138, 107, 139, 225, 139, 227, 139, 228, 138, 123, 139, 480}));
  EXPECT_EQ(t.Encode("İstanbul DİYARBAKIR"), (std::vector<int>{328, 16384, 11231, 1618, 16384, 6786, 4059, 742}));
}

std::string FromHex(const std::string& hex) {
  std::string s;
  for (size_t i = 0; i + 1 < hex.size(); i += 2) s.push_back(static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  return s;
}

std::string Join(const std::vector<int>& ids) {
  std::string s;
  for (int id : ids) {
    if (!s.empty()) s += ' ';
    s += std::to_string(id);
  }
  return s;
}

// A few hundred random strings mixing scripts, whitespace, symbols, case
// pairs and CLIP's special cases: the ids equal CLIP's rules as run by
// /usr/bin/python3 with the `regex` module (clip_reference.py encode).
TEST(ClipTokenizerReference, RandomMixedScriptStringsEqualClip) {
  ROBOHOP_REQUIRE_SHARED(shared);
  const std::string vocab = VocabPath(shared);
  if (!std::filesystem::is_regular_file(vocab)) GTEST_SKIP() << vocab << " is absent; skipping";
  constexpr int kCount = 400;
  std::string out;
  ROBOHOP_CLIP_REFERENCE("encode '" + vocab + "' --seed 16 --count " + std::to_string(kCount), out);
  const auto t = ClipTokenizer::FromVocabFile(vocab);
  std::istringstream in(out);
  std::string line;
  int strings = 0, mismatches = 0;
  size_t tokens = 0;
  while (std::getline(in, line)) {
    const size_t tab = line.find('\t');
    ASSERT_NE(tab, std::string::npos) << line;
    const std::string text = FromHex(line.substr(0, tab));
    const std::string want = line.substr(tab + 1);
    const std::string got = Join(t.Encode(text));
    ++strings;
    tokens += std::count(want.begin(), want.end(), ' ') + (want.empty() ? 0 : 1);
    if (got != want && ++mismatches <= 10) {
      ADD_FAILURE() << "text (UTF-8 hex) " << line.substr(0, tab) << " '" << text << "'\n  CLIP    " << want
                    << "\n  robohop " << got;
    }
  }
  EXPECT_EQ(strings, kCount);
  std::cout << "random strings vs CLIP's rules: " << strings << " strings, " << tokens << " tokens, "
            << mismatches << " differ\n";
  EXPECT_EQ(mismatches, 0);
}

TEST(ClipTokenizerErrors, MissingFile) {
  testing::TempDir dir;
  ExpectLoadError(dir.File("nope.txt.gz"), "not found");
}

TEST(ClipTokenizerErrors, NotGzip) {
  testing::TempDir dir;
  const std::string path = dir.File("plain.txt.gz");
  std::ofstream(path) << "#version: 0.2\ni n\nt h\n";
  ExpectLoadError(path, "not a gzip");
}

TEST(ClipTokenizerErrors, GzipWithGarbage) {
  testing::TempDir dir;
  const std::string garbage = dir.File("garbage.txt.gz");
  WriteGz(garbage, "#version: 0.2\nthis is not a merge line\n");
  ExpectLoadError(garbage, "malformed");
  const std::string few = dir.File("few.txt.gz");
  WriteGz(few, "#version: 0.2\ni n\nt h\n");
  ExpectLoadError(few, "malformed");
}

TEST(ClipTokenizerErrors, TruncatedGzip) {
  testing::TempDir dir;
  const std::string path = dir.File("trunc.txt.gz");
  std::string content = "#version: 0.2\n";
  for (int i = 0; i < 5000; ++i) {
    content += 'a';
    content += std::to_string(i);
    content += " b";
    content += std::to_string(i * 7);
    content += '\n';
  }
  WriteGz(path, content);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  EXPECT_THROW(ClipTokenizer::FromVocabFile(path), Error);
}

}  // namespace
}  // namespace robohop::text
