// The Unicode rules of CLIP's text cleaning and pre-token split, from ICU
// (Debian 12: ICU 72, Unicode 15.0). CLIP (simple_tokenizer.py) lower-cases
// with Python 3's str.lower() and splits with the `regex` module's
// '...|[\p{L}]+|[\p{N}]|[^\s\p{L}\p{N}]+' compiled with IGNORECASE.
#pragma once

#include <string>
#include <string_view>

namespace robohop::text {

// Python 3's str.lower() of the whole text: Unicode's full, locale-independent
// lower-case mapping (SpecialCasing, e.g. U+0130 -> "i\u0307"), with capital
// sigma becoming final sigma by the Final_Sigma context rule (ICU's
// u_strToLower with the root locale). Code points unassigned in Python's
// Unicode version are the only expected difference.
std::u32string ToLowerFull(std::u32string_view text);

// Which part of CLIP's split pattern matches a code point on its own.
enum class SplitClass {
  kSpace,   // \s: collapsed to one ' ' by whitespace_clean, never in a token
  kLetter,  // [\p{L}]+ (General_Category L*)
  kNumber,  // [\p{N}], one per token (General_Category N*)
  kOther,   // [^\s\p{L}\p{N}]+
  kNone,    // matched by no alternative, so findall skips it: with IGNORECASE
            // the negated class also rejects a code point whose case variants
            // are letters or numbers (U+0345 COMBINING GREEK YPOGEGRAMMENI)
};
SplitClass ClassifyForSplit(char32_t c);

// The `regex` module's \s (the White_Space property), as collapsed by CLIP's
// whitespace_clean.
bool IsRegexSpace(char32_t c);

// Python's str.isspace() (General_Category Zs or bidi class WS, B, S; adds
// U+001C..U+001F to \s), as removed by str.strip().
bool IsPythonSpace(char32_t c);

// Simple case folding (CaseFolding.txt C + S), how IGNORECASE compares the
// pattern's literals ("'s" also matches "'\u017f").
char32_t SimpleCaseFold(char32_t c);

}  // namespace robohop::text
