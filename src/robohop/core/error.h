// The one exception type robohop throws for bad input at a library boundary
// (unreadable file, corrupt map, option out of range). The message always
// names the file or option at fault. Broken internal invariants abort instead;
// expected outcomes (no path found) are results, not exceptions.
#pragma once

#include <stdexcept>
#include <string>

namespace robohop {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Throws Error(message) when `ok` is false.
inline void Require(bool ok, const std::string& message) {
  if (!ok) throw Error(message);
}

// Throws Error("<context>: <reason>") unless options.IsValid(&reason).
// (Not Require(o.IsValid(&e), ctx + e): argument order is unspecified, so
// the message may be built before IsValid has filled `e`.)
template <typename Options>
void RequireValid(const Options& options, const std::string& context) {
  std::string reason;
  if (!options.IsValid(&reason)) throw Error(context.empty() ? reason : context + ": " + reason);
}

}  // namespace robohop
