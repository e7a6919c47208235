#include "robohop/core/error.h"

#include <gtest/gtest.h>

namespace robohop {
namespace {

struct RangeOptions {
  int value = 0;
  bool IsValid(std::string* error) const {
    if (value >= 0) return true;
    *error = "RangeOptions.value must be >= 0, got " + std::to_string(value);
    return false;
  }
};

TEST(RequireValid, MessageCarriesTheReasonAndContext) {
  RangeOptions bad;
  bad.value = -3;
  try {
    RequireValid(bad, "--value");
    FAIL() << "expected robohop::Error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "--value: RangeOptions.value must be >= 0, got -3");
  }
  EXPECT_NO_THROW(RequireValid(RangeOptions{}, "--value"));
}

}  // namespace
}  // namespace robohop
