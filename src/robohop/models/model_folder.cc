// Reads and checks a model folder's model.json (model_folder.h).
#include "robohop/models/model_folder.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <vector>

#include "robohop/core/error.h"

namespace robohop::models {
namespace {

namespace fs = std::filesystem;

const std::map<std::string, std::vector<std::string>>& RequiredRoles() {
  static const std::map<std::string, std::vector<std::string>> roles = {
      {"sam", {"image_encoder", "prompt_decoder"}},
      {"fastsam", {"model"}},
      {"dinov2", {"model"}},
      {"dino", {"model"}},
      {"clip", {"image_encoder", "text_encoder", "vocab"}},
  };
  return roles;
}

std::array<float, 3> ReadTriple(const nlohmann::json& j, const std::string& key,
                                const std::string& where, std::array<float, 3> fallback) {
  if (!j.contains(key)) return fallback;
  const auto& v = j.at(key);
  Require(v.is_array() && v.size() == 3, where + ": \"" + key + "\" must be an array of 3 numbers");
  std::array<float, 3> out{};
  for (int i = 0; i < 3; ++i) {
    Require(v[i].is_number(), where + ": \"" + key + "\" must be an array of 3 numbers");
    out[i] = v[i].get<float>();
  }
  return out;
}

}  // namespace

const std::string& ModelFolder::File(const std::string& role) const {
  auto it = files.find(role);
  Require(it != files.end(), "model folder " + dir + " has no \"" + role + "\" file in model.json");
  return it->second;
}

ModelFolder OpenModelFolder(const std::string& dir, const std::string& expected_kind) {
  Require(!dir.empty(), "no model folder given (" + expected_kind + " model)");
  Require(fs::is_directory(dir), "model folder " + dir + " does not exist or is not a directory");
  const std::string manifest_path = (fs::path(dir) / "model.json").string();
  Require(fs::exists(manifest_path), "model folder " + dir +
                                         " has no model.json (write it with tools/export/)");
  ModelFolder folder;
  folder.dir = dir;
  std::ifstream in(manifest_path);
  Require(static_cast<bool>(in), manifest_path + ": cannot be read");
  try {
    in >> folder.manifest;
  } catch (const nlohmann::json::exception& e) {
    throw Error(manifest_path + ": not valid JSON (" + e.what() + ")");
  }
  const nlohmann::json& m = folder.manifest;
  const std::string where = manifest_path;
  Require(m.is_object() && m.value("format", std::string()) == "robohop-model",
          where + ": not a robohop model manifest (\"format\" must be \"robohop-model\")");
  try {
    folder.version = m.value("version", 0);
    Require(folder.version == 1, where + ": unsupported \"version\" " +
                                     std::to_string(folder.version) + " (this robohop reads 1)");
    Require(m.contains("kind") && m["kind"].is_string(), where + ": missing \"kind\"");
    folder.kind = m["kind"].get<std::string>();
    Require(RequiredRoles().count(folder.kind) > 0,
            where + ": unknown \"kind\" '" + folder.kind +
                "' (expected sam, fastsam, dinov2, dino or clip)");
    Require(expected_kind.empty() || folder.kind == expected_kind,
            dir + " is a " + folder.kind + " model, expected " + expected_kind);
    folder.name = m.value("name", folder.kind);
    Require(m.contains("files") && m["files"].is_object(),
            where + ": missing \"files\" object (role -> file name)");
    for (const auto& [role, file] : m["files"].items()) {
      Require(file.is_string(), where + ": files." + role + " must be a file name");
      fs::path p = fs::path(dir) / file.get<std::string>();
      folder.files[role] = p.string();
    }
    for (const std::string& role : RequiredRoles().at(folder.kind)) {
      auto it = folder.files.find(role);
      Require(it != folder.files.end(),
              where + ": files has no \"" + role + "\" entry (a " + folder.kind + " model needs it)");
      Require(fs::is_regular_file(it->second),
              dir + ": missing file " + it->second + " (files." + role + " in model.json)");
      std::ifstream probe(it->second, std::ios::binary);
      Require(static_cast<bool>(probe), it->second + ": cannot be read");
    }
    Require(m.contains("input_size") && m["input_size"].is_array() && m["input_size"].size() == 2,
            where + ": \"input_size\" must be [H, W]");
    folder.input_height = m["input_size"][0].get<int>();
    folder.input_width = m["input_size"][1].get<int>();
    Require(folder.input_height > 0 && folder.input_width > 0 && folder.input_height <= 8192 &&
                folder.input_width <= 8192,
            where + ": \"input_size\" must be positive (at most 8192)");
    folder.pixel_mean = ReadTriple(m, "pixel_mean", where, {0, 0, 0});
    folder.pixel_std = ReadTriple(m, "pixel_std", where, {1, 1, 1});
    for (float s : folder.pixel_std) Require(s > 0, where + ": \"pixel_std\" must be positive");
    folder.feature_dim = m.value("feature_dim", 0);
    Require(folder.feature_dim >= 0 && folder.feature_dim <= 65536,
            where + ": \"feature_dim\" out of range");
    folder.patch_size = m.value("patch_size", 0);
    Require(folder.patch_size >= 0 && folder.patch_size <= 1024,
            where + ": \"patch_size\" out of range");
    bool vit = folder.kind == "dinov2" || folder.kind == "dino";
    if (vit || folder.kind == "clip") {
      Require(folder.feature_dim > 0, where + ": a " + folder.kind + " model needs \"feature_dim\" > 0");
    }
    if (vit) {
      Require(folder.patch_size > 0, where + ": a " + folder.kind + " model needs \"patch_size\"");
      Require(folder.input_height % folder.patch_size == 0 &&
                  folder.input_width % folder.patch_size == 0,
              where + ": \"input_size\" must be a multiple of \"patch_size\"");
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": malformed field (" + e.what() + ")");
  }
  return folder;
}

}  // namespace robohop::models
