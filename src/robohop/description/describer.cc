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
  if (IsModelMethod(method) && model_dir.empty())
    return fail(std::string("model_dir must be set for method \"") + fields::NameOf(method) +
                "\" (a model folder written by tools/export/)");
  if (method == DescriberMethod::kNpy && descriptors_dir.empty())
    return fail("descriptors_dir must be set for method \"npy\"");
  return true;
}

std::unique_ptr<Describer> CreateDescriber(const DescriberOptions& options) {
  std::string error;
  Require(options.IsValid(&error), error);
  switch (options.method) {
    case DescriberMethod::kClassical:
      return CreateClassicalDescriber({});
    case DescriberMethod::kClassicalIllum:
      return CreateClassicalDescriber(IlluminationRobustClassicalOptions());
    case DescriberMethod::kNpy:
      return internal::MakeNpyDescriber(options);
    case DescriberMethod::kDinov2:
    case DescriberMethod::kDino:
    case DescriberMethod::kClip:
      throw Error(std::string("describer \"") + fields::NameOf(options.method) +
                  "\" is a libtorch model: create it with robohop::models::CreateDescriberAny");
    case DescriberMethod::kCallerDescriptors:
      break;  // refused by IsValid (no one chooses it)
  }
  throw Error("describer \"caller-descriptors\" runs no describer: give the frame's descriptors");
}

}  // namespace robohop
