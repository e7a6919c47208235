// Nearest-neighbour retrieval of descriptors by cosine similarity (dot
// products of l2-normalized rows), computed as one GEMM.
#pragma once

#include <cstddef>
#include <vector>

#include "robohop/core/matrix.h"

namespace robohop {

struct RetrievalHit {
  int index = -1;           // row of the database, -1 when the database is empty
  float similarity = 0.f;   // cosine similarity
};

// For every row of `queries`, its most similar row of `database` (both
// l2-normalized, same dimension). Processes the database in blocks so memory
// stays O(Q * block). Throws robohop::Error on a dimension mismatch.
// O(Q * N * D).
std::vector<RetrievalHit> RetrieveBest(const Matrix& queries, const Matrix& database);
// The same against rows [first, end) of `database` only, without a copy
// (sessions/: a session's nodes against the earlier sessions'); hits index
// rows of `database`. Throws robohop::Error on a dimension mismatch or a
// range outside the database. O(Q * (end - first) * D).
std::vector<RetrievalHit> RetrieveBest(const Matrix& queries, const Matrix& database, Eigen::Index first,
                                       Eigen::Index end);

// For every row of `queries`, the `k` most similar rows of `database` among
// rows [first, end) (fewer when the range holds fewer), most similar first,
// ties by the lower row; `similarities`, when given, gets theirs alike.
// The brute-force search issue 28's retrieval index is to replace
// (sessions/links.cc's frame-level search calls it). Throws robohop::Error
// on a dimension mismatch or a range outside the database. O(Q * (end -
// first) * D + Q * (end - first) * log k).
std::vector<std::vector<int>> RetrieveTopK(const Matrix& queries, const Matrix& database, Eigen::Index first,
                                           Eigen::Index end, std::size_t k,
                                           std::vector<std::vector<float>>* similarities = nullptr);

// Rows of `m` scaled to unit norm, as a copy.
Matrix Normalized(const Matrix& m);

}  // namespace robohop
