#include "robohop/text/unicode.h"

#include <unicode/uchar.h>
#include <unicode/ustring.h>
#include <unicode/utf16.h>

#include <cstdint>
#include <vector>

#include "robohop/core/error.h"

namespace robohop::text {
namespace {

bool IsLetterOrNumber(UChar32 c) {
  return (U_GET_GC_MASK(c) & (U_GC_L_MASK | U_GC_N_MASK)) != 0;
}

}  // namespace

std::u32string ToLowerFull(std::u32string_view text) {
  std::vector<UChar> src;
  src.reserve(text.size() + 8);
  for (char32_t cp : text) {
    const auto c = static_cast<UChar32>(cp);
    if (c < 0 || c > 0x10FFFF || U_IS_SURROGATE(c)) {
      src.push_back(0xFFFD);
    } else if (c < 0x10000) {
      src.push_back(static_cast<UChar>(c));
    } else {
      src.push_back(U16_LEAD(c));
      src.push_back(U16_TRAIL(c));
    }
  }
  Require(src.size() <= static_cast<size_t>(INT32_MAX / 4), "ToLowerFull: text too long");
  const auto src_len = static_cast<int32_t>(src.size());
  // Full lower-casing grows a string by at most a few code units per code
  // point (U+0130 -> 2); one retry with the exact size covers any case.
  std::vector<UChar> dst(src.size() + src.size() / 2 + 8);
  UErrorCode status = U_ZERO_ERROR;
  int32_t n = u_strToLower(dst.data(), static_cast<int32_t>(dst.size()), src.data(), src_len, "", &status);
  if (status == U_BUFFER_OVERFLOW_ERROR || n > static_cast<int32_t>(dst.size())) {
    dst.resize(static_cast<size_t>(n));
    status = U_ZERO_ERROR;
    n = u_strToLower(dst.data(), static_cast<int32_t>(dst.size()), src.data(), src_len, "", &status);
  }
  Require(U_SUCCESS(status) || status == U_STRING_NOT_TERMINATED_WARNING,
          std::string("ToLowerFull: ICU u_strToLower failed: ") + u_errorName(status));
  std::u32string out;
  out.reserve(static_cast<size_t>(n));
  for (int32_t i = 0; i < n;) {
    UChar32 c = 0;
    U16_NEXT(dst.data(), i, n, c);
    out.push_back(static_cast<char32_t>(c));
  }
  return out;
}

bool IsRegexSpace(char32_t c) { return u_isUWhiteSpace(static_cast<UChar32>(c)); }

bool IsPythonSpace(char32_t c) {
  const auto cp = static_cast<UChar32>(c);
  if (u_charType(cp) == U_SPACE_SEPARATOR) return true;
  const UCharDirection dir = u_charDirection(cp);
  return dir == U_WHITE_SPACE_NEUTRAL || dir == U_BLOCK_SEPARATOR || dir == U_SEGMENT_SEPARATOR;
}

char32_t SimpleCaseFold(char32_t c) {
  return static_cast<char32_t>(u_foldCase(static_cast<UChar32>(c), U_FOLD_CASE_DEFAULT));
}

SplitClass ClassifyForSplit(char32_t c) {
  const auto cp = static_cast<UChar32>(c);
  if (IsRegexSpace(c)) return SplitClass::kSpace;
  const uint32_t gc = U_GET_GC_MASK(cp);
  if (gc & U_GC_L_MASK) return SplitClass::kLetter;
  if (gc & U_GC_N_MASK) return SplitClass::kNumber;
  // [^\s\p{L}\p{N}] under IGNORECASE: none of the code point's case variants
  // may be in the class either.
  for (UChar32 v : {u_foldCase(cp, U_FOLD_CASE_DEFAULT), u_tolower(cp), u_toupper(cp), u_totitle(cp)}) {
    if (IsLetterOrNumber(v) || u_isUWhiteSpace(v)) return SplitClass::kNone;
  }
  return SplitClass::kOther;
}

}  // namespace robohop::text
