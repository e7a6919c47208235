#include "robohop/graph/graph_options.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "robohop/core/error.h"

namespace robohop {

bool GraphOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (intra_mode != IntraMode::kDelaunay && intra_mode != IntraMode::kComplete)
    return fail("graph option intra_mode has an unknown value");
  if (inter_window < 1)
    return fail("graph option inter_window must be >= 1 (got " + std::to_string(inter_window) + ")");
  if (!std::isfinite(inter_threshold) || inter_threshold < -1.f || inter_threshold > 1.f)
    return fail("graph option inter_threshold must be in [-1, 1] (got " +
                std::to_string(inter_threshold) + ")");
  if (association != Association::kDescriptor && association != Association::kKeypoints &&
      association != Association::kEither && association != Association::kBoth)
    return fail("graph option association has an unknown value");
  return true;
}

const char* AssociationName(Association association) {
  switch (association) {
    case Association::kDescriptor: return "descriptor";
    case Association::kKeypoints: return "keypoints";
    case Association::kEither: return "either";
    case Association::kBoth: return "both";
  }
  return "unknown";
}

Association ParseAssociation(const std::string& text, const std::string& option) {
  for (Association a : {Association::kDescriptor, Association::kKeypoints, Association::kEither, Association::kBoth})
    if (text == AssociationName(a)) return a;
  throw Error(option + ": '" + text + "' is not descriptor, keypoints, either or both");
}

const char* IntraModeName(IntraMode mode) {
  switch (mode) {
    case IntraMode::kDelaunay: return "delaunay";
    case IntraMode::kComplete: return "complete";
  }
  return "unknown";
}

IntraMode ParseIntraMode(const std::string& text) {
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (t == "delaunay" || t == "intra-dt") return IntraMode::kDelaunay;
  if (t == "complete" || t == "intra-all") return IntraMode::kComplete;
  throw Error("graph option intra_mode: unknown value '" + text +
              "' (expected delaunay, intra-dt, complete or intra-all)");
}

}  // namespace robohop
