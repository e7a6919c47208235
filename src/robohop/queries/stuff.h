// Stuff removal (RoboHop, "Querying the Map with Open Vocabulary",
// preprocessing): nodes whose CLIP vector best matches a "stuff" label
// (floor, ceiling, wall) rather than a "thing" label are flagged, and can be
// dropped from the map before object queries.
#pragma once

#include <string>
#include <vector>

#include "robohop/core/map.h"
#include "robohop/core/matrix.h"
#include "robohop/queries/text_encoder.h"

namespace robohop {

struct StuffOptions {
  std::vector<std::string> labels{"floor", "ceiling", "wall"};  // stuff labels
  std::vector<std::string> thing_labels{"object"};
  // A node is stuff when its best-matching label among labels + thing_labels
  // (cosine with the label's text embedding) is one of `labels`.

  // False (and *error naming the field) when labels or thing_labels is empty
  // or holds an empty string.
  bool IsValid(std::string* error) const;
};

// flags[i] is true when row i of `clip` is most similar (cosine) to one of
// the first `num_stuff_labels` rows of `label_embeddings`; ties go to the
// lower label row (so to stuff). Throws robohop::Error on a dimension
// mismatch, no labels, or num_stuff_labels outside [0, label rows].
// O(N * L * C).
std::vector<bool> FlagStuff(const Matrix& clip, const Matrix& label_embeddings,
                            int num_stuff_labels);

// Encodes options.labels then options.thing_labels with `encoder` and flags
// the map's nodes. Throws robohop::Error on invalid options, a map without
// CLIP vectors, or an encoder whose dimension differs from the map's.
std::vector<bool> FlagStuff(const TopologicalMap& map, TextEncoder& encoder,
                            const StuffOptions& options = {});

// A copy of `map` without the nodes where remove[i] is true, nor their edges.
// Survivors keep their order and are renumbered 0.. consistently across
// nodes, segments, descriptor and CLIP rows and edges (edges stay canonical
// and in their order); segment_index is renumbered within each frame. All
// frames are kept, even one left without nodes. Throws robohop::Error when
// remove's size differs from the node count or the map is malformed.
// O(N * (D + C) + E).
TopologicalMap RemoveNodes(const TopologicalMap& map, const std::vector<bool>& remove);

}  // namespace robohop
