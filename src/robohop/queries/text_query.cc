#include "robohop/queries/text_query.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "robohop/core/error.h"
#include "robohop/localization/index.h"

namespace robohop {

std::vector<NodeScore> RankNodes(const TopologicalMap& map, const Vector& text_embedding,
                                 int top_k, const std::vector<bool>* exclude,
                                 const localization::RetrievalIndex* index) {
  Require(map.clip.has_value(), "the map has no CLIP vectors (build it with a CLIP describer)");
  const Matrix& clip = *map.clip;
  Require(static_cast<std::size_t>(clip.rows()) == map.NumNodes(),
          "map: CLIP rows (" + std::to_string(clip.rows()) + ") differ from node count (" +
              std::to_string(map.NumNodes()) + ")");
  Require(text_embedding.size() == clip.cols(),
          "text embedding dimension (" + std::to_string(text_embedding.size()) +
              ") differs from the map's CLIP dimension (" + std::to_string(clip.cols()) + ")");
  Require(top_k >= 0, "top_k must be >= 0 (got " + std::to_string(top_k) + ")");
  Require(exclude == nullptr || exclude->size() == map.NumNodes(),
          "exclude mask size (" + std::to_string(exclude ? exclude->size() : 0) +
              ") differs from node count (" + std::to_string(map.NumNodes()) + ")");

  const float qnorm = text_embedding.norm();
  std::vector<NodeScore> all;
  if (index && index->Kind() == localization::IndexKind::kFaiss && top_k > 0 && clip.rows() > 0 && qnorm > 0.f) {
    Require(index->Size() == map.NumNodes() && index->Dim() == clip.cols(),
            "the CLIP index holds " + std::to_string(index->Size()) + " rows of dimension " +
                std::to_string(index->Dim()) + ", not the map's " + std::to_string(map.NumNodes()) + " x " +
                std::to_string(clip.cols()));
    const std::size_t excluded =
        exclude ? static_cast<std::size_t>(std::count(exclude->begin(), exclude->end(), true)) : 0;
    const Matrix q = (text_embedding / qnorm).transpose();
    for (const RetrievalHit& h : index->Search(q, static_cast<std::size_t>(top_k) + excluded)[0]) {
      if (exclude && (*exclude)[static_cast<std::size_t>(h.index)]) continue;
      all.push_back({NodeId(static_cast<std::uint32_t>(h.index)), std::isnan(h.similarity) ? -2.f : h.similarity});
    }
  } else if (clip.rows() > 0) {
    all.reserve(map.NumNodes());
    const Vector dots = clip * text_embedding;
    for (Eigen::Index i = 0; i < clip.rows(); ++i) {
      if (exclude && (*exclude)[static_cast<std::size_t>(i)]) continue;
      const float denom = clip.row(i).norm() * qnorm;
      float score = denom > 0.f ? dots[i] / denom : 0.f;
      if (std::isnan(score)) score = -2.f;  // keeps the order strict and NaN last
      all.push_back({NodeId(static_cast<std::uint32_t>(i)), score});
    }
  }
  const auto better = [](const NodeScore& a, const NodeScore& b) {
    if (a.score != b.score) return a.score > b.score;
    return a.node < b.node;
  };
  const std::size_t k = std::min(all.size(), static_cast<std::size_t>(top_k));
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(k), all.end(), better);
  all.resize(k);
  return all;
}

}  // namespace robohop
