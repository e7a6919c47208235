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
  const bool model = method == "dinov2" || method == "dino" || method == "clip";
  if (method != "classical" && method != "classical-illum" && method != "npy" && !model)
    return fail("DescriberOptions.method: unknown method \"" + method +
                "\"; valid: \"classical\", \"classical-illum\", \"npy\", \"dinov2\", \"dino\", \"clip\"");
  if (model && model_dir.empty())
    return fail("DescriberOptions.model_dir must be set for method \"" + method +
                "\" (a model folder written by tools/export/)");
  if (model && device != "cpu" && device != "cuda")
    return fail("DescriberOptions.device must be \"cpu\" or \"cuda\", got \"" + device + "\"");
  if (method == "npy" && descriptors_dir.empty())
    return fail("DescriberOptions.descriptors_dir must be set for method \"npy\"");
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
