#include "robohop/localization/retrieval.h"

#include <algorithm>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "robohop/core/error.h"

namespace robohop {
namespace {

// `rows` x `dim` Gaussian rows scaled to unit norm, drawn from `rng`.
Matrix RandomUnitRows(Eigen::Index rows, Eigen::Index dim, std::mt19937& rng) {
  std::normal_distribution<float> g;
  Matrix m(rows, dim);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = g(rng);
  NormalizeRows(m);
  return m;
}

TEST(Retrieval, MatchesBruteForceAcrossBlocks) {
  std::mt19937 rng(3);
  const Matrix db = RandomUnitRows(20000, 16, rng);  // > one block of 8192
  const Matrix q = RandomUnitRows(7, 16, rng);
  const auto hits = RetrieveBest(q, db);
  ASSERT_EQ(hits.size(), 7u);
  for (Eigen::Index r = 0; r < q.rows(); ++r) {
    int best = 0;
    float bs = -2;
    for (Eigen::Index i = 0; i < db.rows(); ++i) {
      const float s = q.row(r).dot(db.row(i));
      if (s > bs) { bs = s; best = int(i); }
    }
    EXPECT_EQ(hits[r].index, best);
    EXPECT_NEAR(hits[r].similarity, bs, 1e-5);
  }
}

TEST(Retrieval, ExactCopyIsFound) {
  Matrix db = Matrix::Identity(5, 5);
  Matrix q = db.row(3);
  const auto hits = RetrieveBest(q, db);
  EXPECT_EQ(hits[0].index, 3);
  EXPECT_FLOAT_EQ(hits[0].similarity, 1.f);
}

TEST(Retrieval, DimensionMismatchThrows) {
  EXPECT_THROW(RetrieveBest(Matrix::Ones(2, 3), Matrix::Ones(4, 5)), Error);
}

TEST(Retrieval, EmptyDatabaseGivesNoHit) {
  const auto hits = RetrieveBest(Matrix::Ones(2, 3), Matrix(0, 3));
  EXPECT_EQ(hits[0].index, -1);
}

TEST(Retrieval, ARowRangeSearchesOnlyThoseRows) {
  const Matrix db = Matrix::Identity(6, 6);
  const Matrix q = db.topRows(4);
  const auto hits = RetrieveBest(q, db, 2, 4);  // rows 2 and 3 only
  ASSERT_EQ(hits.size(), 4u);
  EXPECT_EQ(hits[2].index, 2);
  EXPECT_EQ(hits[3].index, 3);
  EXPECT_TRUE(hits[0].index == 2 || hits[0].index == 3);  // row 0 is orthogonal to both
  EXPECT_FLOAT_EQ(hits[0].similarity, 0.f);
  EXPECT_EQ(RetrieveBest(q, db, 3, 3)[0].index, -1);
  EXPECT_THROW(RetrieveBest(q, db, 2, 7), Error);
}

TEST(Retrieval, TopKIsTheBruteForceRankingAcrossBlocks) {
  std::mt19937 rng(5);
  const Matrix db = RandomUnitRows(5000, 8, rng);  // > two blocks of 2048
  const Matrix q = RandomUnitRows(3, 8, rng);
  std::vector<std::vector<float>> sims;
  const auto top = RetrieveTopK(q, db, 100, 4900, 7, &sims);
  ASSERT_EQ(top.size(), 3u);
  for (Eigen::Index r = 0; r < q.rows(); ++r) {
    std::vector<std::pair<float, int>> all;
    for (int i = 100; i < 4900; ++i) all.push_back({-q.row(r).dot(db.row(i)), i});
    std::sort(all.begin(), all.end());
    ASSERT_EQ(top[r].size(), 7u);
    for (int j = 0; j < 7; ++j) {
      EXPECT_EQ(top[r][j], all[j].second);
      EXPECT_NEAR(sims[r][j], -all[j].first, 1e-5);
    }
    // The best of the ranking is RetrieveBest's hit.
    EXPECT_EQ(top[r][0], RetrieveBest(q, db, 100, 4900)[r].index);
  }
}

TEST(Retrieval, TopKTiesGoToTheLowerRowAndAShortRangeGivesWhatItHas) {
  const Matrix db = Matrix::Ones(6, 2);  // all equal
  const auto top = RetrieveTopK(Matrix::Ones(1, 2), db, 1, 5, 3);
  EXPECT_EQ(top[0], (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(RetrieveTopK(Matrix::Ones(1, 2), db, 4, 6, 10)[0], (std::vector<int>{4, 5}));
  EXPECT_TRUE(RetrieveTopK(Matrix::Ones(1, 2), db, 3, 3, 4)[0].empty());
  EXPECT_TRUE(RetrieveTopK(Matrix::Ones(1, 2), db, 0, 6, 0)[0].empty());
  EXPECT_THROW(RetrieveTopK(Matrix::Ones(1, 2), db, 2, 7, 1), Error);
  EXPECT_THROW(RetrieveTopK(Matrix::Ones(1, 3), db, 0, 6, 1), Error);
}

}  // namespace
}  // namespace robohop
