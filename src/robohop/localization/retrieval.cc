#include "robohop/localization/retrieval.h"

#include <algorithm>

#include "robohop/core/error.h"
#include "robohop/graph/dot_kernel.h"

namespace robohop {

std::vector<RetrievalHit> RetrieveBest(const Matrix& queries, const Matrix& database) {
  return RetrieveBest(queries, database, 0, database.rows());
}

std::vector<RetrievalHit> RetrieveBest(const Matrix& queries, const Matrix& database, Eigen::Index first,
                                       Eigen::Index end) {
  Require(0 <= first && first <= end && end <= database.rows(),
          "retrieval: rows [" + std::to_string(first) + ", " + std::to_string(end) + ") are outside a database of " +
              std::to_string(database.rows()));
  std::vector<RetrievalHit> hits(static_cast<std::size_t>(queries.rows()));
  if (queries.rows() == 0 || end == first) return hits;
  Require(queries.cols() == database.cols(),
          "retrieval: query descriptors have dimension " + std::to_string(queries.cols()) +
              " but the map's have " + std::to_string(database.cols()));
  constexpr Eigen::Index kBlock = 2048;
  Matrix scores;
  for (Eigen::Index start = first; start < end; start += kBlock) {
    const Eigen::Index n = std::min(kBlock, end - start);
    scores.resize(queries.rows(), n);
    // Runtime-dispatched AVX2/FMA kernel (Eigen's GEMM without -march is SSE2).
    internal::DotProducts(queries.data(), queries.rows(), database.row(start).data(), n,
                          queries.cols(), scores.data());
    for (Eigen::Index q = 0; q < scores.rows(); ++q) {
      Eigen::Index best;
      const float s = scores.row(q).maxCoeff(&best);
      RetrievalHit& hit = hits[static_cast<std::size_t>(q)];
      if (hit.index < 0 || s > hit.similarity) hit = {static_cast<int>(start + best), s};
    }
  }
  return hits;
}

Matrix Normalized(const Matrix& m) {
  Matrix out = m;
  NormalizeRows(out);
  return out;
}

}  // namespace robohop
