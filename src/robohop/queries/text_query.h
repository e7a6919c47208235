// Ranking map nodes against a text embedding by cosine similarity with the
// map's per-node CLIP image vectors (map.clip).
#pragma once

namespace robohop::localization {
class RetrievalIndex;
}

#include <vector>

#include "robohop/core/map.h"
#include "robohop/core/matrix.h"

namespace robohop {

struct NodeScore {
  NodeId node;
  float score = 0.f;  // cosine similarity, in [-1, 1]
};

// The `top_k` nodes most similar to `text_embedding` (cosine against the rows
// of map.clip; neither side needs to be normalized, a zero row scores 0),
// best first, ties by lower node id. top_k is clamped to the number of
// eligible nodes. Nodes with (*exclude)[i] true are skipped.
// Throws robohop::Error when the map has no CLIP vectors, the embedding's
// dimension differs from the map's, top_k < 0, or exclude's size differs
// from the node count. O(N * C + N log k).
// With `index` (a FAISS index of the normalized CLIP rows,
// localization/stored_index.h ClipIndexRows / OpenIndex "clip"; issue 28)
// the top_k + excluded nodes it finds are ranked instead of every node
// (approximate; an exact-kind index is ignored: the product above is it).
std::vector<NodeScore> RankNodes(const TopologicalMap& map, const Vector& text_embedding,
                                 int top_k, const std::vector<bool>* exclude = nullptr,
                                 const localization::RetrievalIndex* index = nullptr);

}  // namespace robohop
