// A map's CLIP text side, opened once for every front end that turns text
// into nodes (query, plan --from-text, navigate --goal-text, the viewer, the
// ROS navigator): the text encoder of the CLIP model the map was built with
// (or another folder of the same width) and the nodes the map flagged as
// stuff.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "robohop/core/device.h"
#include "robohop/core/map.h"
#include "robohop/localization/index.h"
#include "robohop/queries/stuff.h"
#include "robohop/queries/text_encoder.h"

namespace robohop {

struct MapClip {
  std::unique_ptr<TextEncoder> encoder;
  std::vector<bool> stuff;  // flagged nodes to skip (empty: none)
  std::string model_dir;
  // The index text queries search (RankNodes' `index`; issue 28): the one
  // `robohop index MAP --rows clip` stored when current, else one built for
  // a map of auto_threshold_nodes nodes or more; none below (exact).
  std::shared_ptr<const localization::RetrievalIndex> index;
};

// Opens the encoder of `clip_model`, or of the folder the map's build options
// record when empty, on `device`; computes the stuff flags (map
// --flag-stuff) unless include_stuff. Throws robohop::Error naming
// `map_path` when the map has no CLIP vectors or records no folder, when
// libtorch is unavailable, or when the encoder's width differs from the
// map's CLIP vectors.
// The stuff rule the map was built with when it flags stuff (`map
// --flag-stuff`: labels and thing labels as recorded), nullopt otherwise.
// FlagStuff(map, encoder, *rule) gives MapClip::stuff with any encoder of
// the map's CLIP width (Python's own, too). Throws robohop::Error when the
// recorded build options do not parse.
std::optional<StuffOptions> MapStuffRule(const TopologicalMap& map);

// The index as `index` asks (localization/stored_index.h OpenIndex "clip";
// `warn` gets why a stored one was not used).
MapClip OpenMapClip(const TopologicalMap& map, const std::string& map_path, const std::string& clip_model,
                    Device device, bool include_stuff, const localization::IndexOptions& index = {},
                    const std::function<void(const std::string&)>& warn = {});

}  // namespace robohop
