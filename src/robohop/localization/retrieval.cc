#include "robohop/localization/retrieval.h"

#include <algorithm>
#include <utility>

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

std::vector<std::vector<int>> RetrieveTopK(const Matrix& queries, const Matrix& database, Eigen::Index first,
                                           Eigen::Index end, std::size_t k,
                                           std::vector<std::vector<float>>* similarities) {
  Require(0 <= first && first <= end && end <= database.rows(),
          "retrieval: rows [" + std::to_string(first) + ", " + std::to_string(end) + ") are outside a database of " +
              std::to_string(database.rows()));
  const auto rows = static_cast<std::size_t>(queries.rows());
  std::vector<std::vector<int>> out(rows);
  if (similarities) similarities->assign(rows, {});
  if (rows == 0 || end == first || k == 0) return out;
  Require(queries.cols() == database.cols(),
          "retrieval: query descriptors have dimension " + std::to_string(queries.cols()) +
              " but the database's have " + std::to_string(database.cols()));
  // Per query a heap of the k best so far, the worst on top: lower
  // similarity, or the same similarity and the higher row.
  using Hit = std::pair<float, int>;
  const auto better = [](const Hit& x, const Hit& y) { return x.first != y.first ? x.first > y.first : x.second < y.second; };
  std::vector<std::vector<Hit>> heaps(rows);
  constexpr Eigen::Index kBlock = 2048;
  Matrix scores;
  for (Eigen::Index start = first; start < end; start += kBlock) {
    const Eigen::Index n = std::min(kBlock, end - start);
    scores.resize(queries.rows(), n);
    internal::DotProducts(queries.data(), queries.rows(), database.row(start).data(), n, queries.cols(),
                          scores.data());
    for (std::size_t q = 0; q < rows; ++q) {
      std::vector<Hit>& heap = heaps[q];
      const float* s = scores.row(static_cast<Eigen::Index>(q)).data();
      for (Eigen::Index j = 0; j < n; ++j) {
        const Hit hit{s[j], static_cast<int>(start + j)};
        if (heap.size() < k) {
          heap.push_back(hit);
          std::push_heap(heap.begin(), heap.end(), better);
        } else if (better(hit, heap.front())) {
          std::pop_heap(heap.begin(), heap.end(), better);
          heap.back() = hit;
          std::push_heap(heap.begin(), heap.end(), better);
        }
      }
    }
  }
  for (std::size_t q = 0; q < rows; ++q) {
    std::sort(heaps[q].begin(), heaps[q].end(), better);
    for (const Hit& h : heaps[q]) out[q].push_back(h.second);
    if (similarities)
      for (const Hit& h : heaps[q]) (*similarities)[q].push_back(h.first);
  }
  return out;
}

Matrix Normalized(const Matrix& m) {
  Matrix out = m;
  NormalizeRows(out);
  return out;
}

}  // namespace robohop
