#include "robohop/mapping/map_clip.h"

#include "robohop/core/error.h"
#include "robohop/localization/stored_index.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/models/clip_text_encoder.h"
#include "robohop/models/runtime.h"
#include "robohop/queries/stuff.h"

namespace robohop {

namespace {

std::optional<StuffOptions> StuffRule(const MapBuildOptions& build) {
  if (build.clip.stuff != "flag") return std::nullopt;
  StuffOptions so;
  so.labels = build.clip.stuff_labels;
  so.thing_labels = build.clip.thing_labels;
  return so;
}

}  // namespace

std::optional<StuffOptions> MapStuffRule(const TopologicalMap& map) { return StuffRule(BuildOptionsOf(map)); }

MapClip OpenMapClip(const TopologicalMap& map, const std::string& map_path, const std::string& clip_model,
                    Device device, bool include_stuff, const localization::IndexOptions& index,
                    const std::function<void(const std::string&)>& warn) {
  Require(models::TorchEnabled(), "CLIP queries: " + models::TorchDisabledMessage());
  Require(map.clip.has_value(),
          map_path + " has no CLIP vectors: build it with `robohop map IMAGES -o " + map_path +
              " --clip-model DIR` (a CLIP model folder, see tools/export/export_clip.py)");
  const MapBuildOptions build = BuildOptionsOf(map);
  MapClip c;
  c.model_dir = clip_model.empty() ? build.clip.model_dir : clip_model;
  Require(!c.model_dir.empty(), map_path + ": the map records no CLIP model folder; pass --clip-model DIR");
  c.encoder = models::CreateClipTextEncoder(c.model_dir, device);
  Require(c.encoder->Dim() == map.clip->cols(),
          c.model_dir + ": CLIP text embeddings have " + std::to_string(c.encoder->Dim()) +
              " dimensions, the map's CLIP vectors " + std::to_string(map.clip->cols()) +
              " (was the map built with another CLIP model?)");
  if (const std::optional<StuffOptions> rule = StuffRule(build); rule && !include_stuff)
    c.stuff = FlagStuff(map, *c.encoder, *rule);
  Matrix rows;
  c.index = localization::OpenApproximateIndex(
      map_path, map, localization::kClipIndexName, 0,
      [&]() -> const Matrix& { return rows = localization::ClipIndexRows(map); }, index, warn);
  return c;
}

}  // namespace robohop
