// A model folder: `model.json` (the manifest) beside the TorchScript files
// it names, written once by tools/export/ with the user's own PyTorch and
// the official model code. Reading a folder checks the manifest against the
// files and says exactly what is wrong. Torch-free header.
//
// model.json:
//   {
//     "format": "robohop-model",      // fixed: refuses foreign JSON
//     "version": 1,                   // manifest format version
//     "kind": "sam" | "fastsam" | "dinov2" | "dino" | "clip",
//     "name": "dinov2_vits14",        // model variant, stored in maps
//     "files": {"<role>": "<file>.pt", ...},  // roles per kind, below
//     "input_size": [H, W],           // network input (SAM: [1024, 1024])
//     "pixel_mean": [r, g, b], "pixel_std": [r, g, b],  // on 0..255 RGB
//     "feature_dim": D,               // descriptor / embedding width
//     "patch_size": 14,               // ViT kinds
//     "outputs": {...}                // kind-specific layout notes
//   }
// Roles: sam: image_encoder, prompt_decoder; fastsam: model;
// dinov2/dino: model; clip: image_encoder, text_encoder, vocab (the
// bpe_simple_vocab_16e6.txt(.gz) file).
#pragma once

#include <array>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace robohop::models {

struct ModelFolder {
  std::string dir;
  std::string kind;
  std::string name;
  int version = 1;
  std::map<std::string, std::string> files;  // role -> absolute path (exists)
  int input_height = 0, input_width = 0;
  std::array<float, 3> pixel_mean{0, 0, 0};
  std::array<float, 3> pixel_std{1, 1, 1};
  int feature_dim = 0;
  int patch_size = 0;
  nlohmann::json manifest;  // the whole model.json

  // Path of a role's file; throws robohop::Error naming the folder and role.
  const std::string& File(const std::string& role) const;
};

// Reads and checks DIR/model.json: format/version, kind == expected_kind
// (message: "DIR is a <kind> model, expected <expected>"), required roles
// present and their files readable, sizes/mean/std/dims sane. Throws
// robohop::Error naming DIR and the field or file.
ModelFolder OpenModelFolder(const std::string& dir, const std::string& expected_kind);

}  // namespace robohop::models
