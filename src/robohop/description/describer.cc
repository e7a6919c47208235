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
  if (!fields::CheckRanges(*this, error)) return false;  // the declared choices (Describe)
  const bool model = method == "dinov2" || method == "dino" || method == "clip";
  if (model && model_dir.empty())
    return fail("model_dir must be set for method \"" + method + "\" (a model folder written by tools/export/)");
  if (method == "npy" && descriptors_dir.empty()) return fail("descriptors_dir must be set for method \"npy\"");
  return true;
}

std::unique_ptr<Describer> CreateDescriber(const DescriberOptions& options) {
  std::string error;
  Require(options.IsValid(&error), error);
  Require(options.method == "classical" || options.method == "classical-illum" ||
              options.method == "npy",
          "describer \"" + options.method +
              "\" is a libtorch model: create it with robohop::models::CreateDescriberAny");
  if (options.method == "classical") return CreateClassicalDescriber({});
  if (options.method == "classical-illum")
    return CreateClassicalDescriber(IlluminationRobustClassicalOptions());
  return internal::MakeNpyDescriber(options);
}

}  // namespace robohop
