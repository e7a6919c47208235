#include "robohop/queries/text_encoder.h"

namespace robohop {

TextEncoder::~TextEncoder() = default;

}  // namespace robohop
