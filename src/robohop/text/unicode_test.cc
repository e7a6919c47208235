#include "robohop/text/unicode.h"

#include <gtest/gtest.h>

#include <map>
#include <sstream>
#include <string>

#include "robohop/text/clip_reference_runner.h"

namespace robohop::text {
namespace {

std::string Hex(const std::u32string& s) {
  std::ostringstream o;
  o << std::uppercase << std::hex;
  for (size_t i = 0; i < s.size(); ++i) o << (i ? " " : "") << static_cast<uint32_t>(s[i]);
  return o.str();
}

bool IsSurrogate(char32_t c) { return c >= 0xD800 && c <= 0xDFFF; }

TEST(Unicode, ToLowerFullExamples) {
  EXPECT_EQ(ToLowerFull(U"Ｆｕｌｌｗｉｄｔｈ"), U"ｆｕｌｌｗｉｄｔｈ");
  EXPECT_EQ(ToLowerFull(U"ΣΊΣΥΦΟΣ"), U"σίσυφος");                 // Final_Sigma at the end only
  EXPECT_EQ(ToLowerFull(U"ΣΊΣΥΦΟΣ ΟΔΥΣΣΕΥΣ."), U"σίσυφος οδυσσευς.");
  EXPECT_EQ(ToLowerFull(U"Σ"), U"σ");                               // not preceded by a cased letter
  EXPECT_EQ(ToLowerFull(U"ΑΣ'Α"), U"ασ'α");                         // ' is case-ignorable
  EXPECT_EQ(ToLowerFull(U"İstanbul DİYARBAKIR"), U"i\u0307stanbul di\u0307yarbakir");
  EXPECT_EQ(ToLowerFull(U"ẞ Ǆ ǅ \u212A \U00010400"), U"ß ǆ ǆ k \U00010428");
  EXPECT_EQ(ToLowerFull(U""), U"");
}

TEST(Unicode, ClassesExamples) {
  EXPECT_EQ(ClassifyForSplit(U'a'), SplitClass::kLetter);
  EXPECT_EQ(ClassifyForSplit(U'Ｆ'), SplitClass::kLetter);
  EXPECT_EQ(ClassifyForSplit(U'中'), SplitClass::kLetter);
  EXPECT_EQ(ClassifyForSplit(U'7'), SplitClass::kNumber);
  EXPECT_EQ(ClassifyForSplit(U'²'), SplitClass::kNumber);
  EXPECT_EQ(ClassifyForSplit(U'Ⅻ'), SplitClass::kNumber);
  EXPECT_EQ(ClassifyForSplit(U'€'), SplitClass::kOther);
  EXPECT_EQ(ClassifyForSplit(U'☕'), SplitClass::kOther);
  EXPECT_EQ(ClassifyForSplit(U'\u0307'), SplitClass::kOther);
  EXPECT_EQ(ClassifyForSplit(U'\u0345'), SplitClass::kNone);
  EXPECT_EQ(ClassifyForSplit(U'\u3000'), SplitClass::kSpace);
  EXPECT_EQ(ClassifyForSplit(U'\x1c'), SplitClass::kOther);  // str.isspace(), but not \s
  EXPECT_TRUE(IsPythonSpace(U'\x1c'));
  EXPECT_FALSE(IsRegexSpace(U'\x1c'));
  EXPECT_EQ(SimpleCaseFold(U'ſ'), U's');
}

// For every code point (surrogates aside; the BMP and the other planes),
// ToLowerFull equals Python 3's str.lower(), generated now by /usr/bin/python3.
TEST(UnicodeReference, ToLowerEqualsPythonForEveryCodePoint) {
  std::string out;
  ROBOHOP_CLIP_REFERENCE("lower", out);
  std::map<char32_t, std::u32string> expected;
  std::istringstream in(out);
  std::string line;
  long checked = -1;
  while (std::getline(in, line)) {
    if (line.rfind("# checked ", 0) == 0) { checked = std::stol(line.substr(10)); continue; }
    std::istringstream fields(line);
    std::string hex;
    fields >> hex;
    const auto cp = static_cast<char32_t>(std::stoul(hex, nullptr, 16));
    std::u32string low;
    while (fields >> hex) low.push_back(static_cast<char32_t>(std::stoul(hex, nullptr, 16)));
    expected[cp] = low;
  }
  ASSERT_EQ(checked, 0x110000 - 0x800) << "incomplete table from clip_reference.py lower";
  ASSERT_GT(expected.size(), 1000u);
  int bmp = 0, all = 0, bmp_mismatches = 0, mismatches = 0;
  for (char32_t c = 0; c < 0x110000; ++c) {
    if (IsSurrogate(c)) continue;
    const auto it = expected.find(c);
    const std::u32string want = it == expected.end() ? std::u32string(1, c) : it->second;
    const std::u32string got = ToLowerFull(std::u32string(1, c));
    ++all;
    if (c < 0x10000) ++bmp;
    if (got != want) {
      ++mismatches;
      if (c < 0x10000) ++bmp_mismatches;
      if (mismatches <= 20) ADD_FAILURE() << "U+" << Hex(std::u32string(1, c)) << ": Python " << Hex(want) << ", robohop " << Hex(got);
    }
  }
  EXPECT_EQ(bmp, 0x10000 - 0x800);
  std::cout << "ToLowerFull vs str.lower(): " << bmp << " BMP code points, " << bmp_mismatches << " differ; " << all
            << " in all planes, " << mismatches << " differ\n";
  EXPECT_EQ(mismatches, 0);
}

// For every code point, the split class and both whitespace tests equal the
// `regex` module's (CLIP's pattern, IGNORECASE) and str.isspace().
TEST(UnicodeReference, ClassesEqualRegexForEveryCodePoint) {
  std::string out;
  ROBOHOP_CLIP_REFERENCE("classes", out);
  std::istringstream in(out);
  std::string first, last, cls;
  long covered = 0, mismatches = 0;
  while (in >> first >> last >> cls) {
    const auto a = static_cast<char32_t>(std::stoul(first, nullptr, 16));
    const auto b = static_cast<char32_t>(std::stoul(last, nullptr, 16));
    const bool py_space = cls.size() > 1 && cls[1] == '+';
    SplitClass want = SplitClass::kNone;
    switch (cls[0]) {
      case 'L': want = SplitClass::kLetter; break;
      case 'N': want = SplitClass::kNumber; break;
      case 'O': want = SplitClass::kOther; break;
      case 'S': want = SplitClass::kSpace; break;
      default: break;
    }
    for (char32_t c = a; c <= b; ++c) {
      ++covered;
      const bool ok = ClassifyForSplit(c) == want && IsPythonSpace(c) == py_space &&
                      IsRegexSpace(c) == (want == SplitClass::kSpace);
      if (!ok && ++mismatches <= 20) {
        ADD_FAILURE() << "U+" << Hex(std::u32string(1, c)) << ": reference " << cls << ", robohop class "
                      << static_cast<int>(ClassifyForSplit(c)) << " isspace " << IsPythonSpace(c);
      }
    }
  }
  EXPECT_EQ(covered, 0x110000 - 0x800) << "incomplete table from clip_reference.py classes";
  std::cout << "split classes vs regex: " << covered << " code points, " << mismatches << " differ\n";
  EXPECT_EQ(mismatches, 0);
}

}  // namespace
}  // namespace robohop::text
