#include "robohop/localization/retrieval.h"

#include <random>

#include <gtest/gtest.h>

#include "robohop/core/error.h"

namespace robohop {
namespace {

TEST(Retrieval, MatchesBruteForceAcrossBlocks) {
  std::mt19937 rng(3);
  std::normal_distribution<float> g;
  Matrix db(20000, 16), q(7, 16);  // > one block of 8192
  for (Eigen::Index i = 0; i < db.size(); ++i) db.data()[i] = g(rng);
  for (Eigen::Index i = 0; i < q.size(); ++i) q.data()[i] = g(rng);
  NormalizeRows(db);
  NormalizeRows(q);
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

}  // namespace
}  // namespace robohop
