#include "robohop/description/describer.h"

#include "robohop/core/error.h"
#include "robohop/description/classical.h"
#include "robohop/description/describers_internal.h"

namespace robohop {

bool DescriberOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (method != "classical" && method != "npy")
    return fail("DescriberOptions.method: unknown method \"" + method +
                "\"; valid: \"classical\", \"npy\"");
  if (method == "npy" && descriptors_dir.empty())
    return fail("DescriberOptions.descriptors_dir must be set for method \"npy\"");
  return true;
}

std::unique_ptr<Describer> CreateDescriber(const DescriberOptions& options) {
  std::string error;
  Require(options.IsValid(&error), error);
  if (options.method == "classical") return CreateClassicalDescriber({});
  return internal::MakeNpyDescriber(options);
}

}  // namespace robohop
