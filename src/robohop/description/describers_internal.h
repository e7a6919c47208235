// Constructors of the built-in describers, used by CreateDescriber.
#pragma once

#include <memory>

#include "robohop/description/describer.h"

namespace robohop::internal {

std::unique_ptr<Describer> MakeNpyDescriber(const DescriberOptions& options);

}  // namespace robohop::internal
