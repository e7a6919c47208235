// CLIP's text side as a robohop::TextEncoder: the C++ CLIP BPE tokenizer
// (text/clip_tokenizer.h, the folder's vocab file) and the folder's
// text_encoder TorchScript (int64 tokens [N, context_length] -> [N, D]);
// rows l2-normalized. Loading checks the folder and the output shape on a
// probe input. Throws TorchDisabledMessage() without libtorch.
#pragma once

#include <memory>
#include <string>

#include "robohop/core/device.h"
#include "robohop/queries/text_encoder.h"

namespace robohop::models {

std::unique_ptr<TextEncoder> CreateClipTextEncoder(const std::string& model_dir, Device device = Device::kCpu);

}  // namespace robohop::models
