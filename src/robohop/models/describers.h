// Neural segment describers (libtorch) behind robohop::Describer:
//  - "dinov2" / "dino": the image resized to the model's input size (a
//    multiple of the patch size), dense patch tokens of the exported layer
//    on the patch grid, area-weighted pooling of each mask at patch
//    resolution (PatchWeights), rows l2-normalized. Name() is
//    "<kind>:<model name>:<layer>" (e.g. "dinov2:dinov2_vits14:11").
//  - "clip": each segment's padded square bbox crop, background set to the
//    model's pixel mean, resized to the input size, encoded in batches by the
//    CLIP image encoder, rows l2-normalized. Name() is "clip:<model name>".
// Loading checks the model folder (model_folder.h) and runs the model once on
// a probe input: "wrong output shape on a probe input" names the folder and
// both shapes. In a build without libtorch both throw TorchDisabledMessage().
#pragma once

#include <memory>

#include "robohop/description/describer.h"

namespace robohop::models {

// options.method "dinov2" or "dino"; options.model_dir / device.
std::unique_ptr<Describer> CreateDinoDescriber(const DescriberOptions& options);
// options.method "clip".
std::unique_ptr<Describer> CreateClipDescriber(const DescriberOptions& options);

}  // namespace robohop::models
