#include "robohop/graph/aggregation.h"

#include <random>

#include <gtest/gtest.h>

#include "robohop/core/error.h"

namespace robohop {
namespace {

// Dense D~^-1 (A + I) H with A built from distinct undirected neighbours.
Matrix DenseStep(const Eigen::MatrixXd& a, const Matrix& h) {
  const Eigen::Index n = a.rows();
  Eigen::MatrixXd at = a + Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd deg = at.rowwise().sum();
  const Eigen::MatrixXd p = deg.cwiseInverse().asDiagonal() * at;
  return (p * h.cast<double>()).cast<float>();
}

TEST(Aggregate, MatchesDenseComputation) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 2 + static_cast<int>(rng() % 25);
    const int d = trial < 7 ? 1 + static_cast<int>(rng() % 9) : 64 + static_cast<int>(rng() % 40);
    Matrix h0 = Matrix::Random(n, d);
    NormalizeRows(h0);
    std::vector<Edge> edges;
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    const int m = static_cast<int>(rng() % (2 * n));
    for (int k = 0; k < m; ++k) {
      const int i = static_cast<int>(rng() % n), j = static_cast<int>(rng() % n);
      if (i == j) continue;
      edges.push_back(MakeEdge(NodeId(i), NodeId(j), k % 2 ? EdgeType::kInter : EdgeType::kIntra));
      a(i, j) = a(j, i) = 1;
    }
    for (int layers = 1; layers <= 3; ++layers) {
      const auto out = Aggregate(h0, edges, layers);
      ASSERT_EQ(out.size(), static_cast<std::size_t>(layers + 1));
      EXPECT_TRUE(out[0].isApprox(h0));
      Matrix expected = h0;
      for (int l = 1; l <= layers; ++l) {
        expected = DenseStep(a, expected);
        ASSERT_EQ(out[l].rows(), n);
        EXPECT_LT((out[l] - expected).cwiseAbs().maxCoeff(), 1e-5f) << "layer " << l;
      }
    }
  }
}

TEST(Aggregate, IsolatedNodeKeepsItsDescriptor) {
  Matrix h0(3, 2);
  h0 << 1, 0, 0, 1, 0.6f, 0.8f;
  const auto out = Aggregate(h0, {MakeEdge(NodeId(0), NodeId(1), EdgeType::kIntra)}, 2);
  EXPECT_TRUE(out[1].row(2).isApprox(h0.row(2)));
  EXPECT_TRUE(out[2].row(2).isApprox(h0.row(2)));
  EXPECT_FLOAT_EQ(out[1](0, 0), 0.5f);
  EXPECT_FLOAT_EQ(out[1](0, 1), 0.5f);
}

TEST(Aggregate, DuplicateEdgesCountOnce) {
  Matrix h0(3, 1);
  h0 << 3, 6, 9;
  const std::vector<Edge> once = {MakeEdge(NodeId(0), NodeId(1), EdgeType::kIntra),
                                  MakeEdge(NodeId(0), NodeId(2), EdgeType::kInter)};
  std::vector<Edge> repeated = once;
  repeated.push_back(MakeEdge(NodeId(1), NodeId(0), EdgeType::kIntra));
  repeated.push_back(MakeEdge(NodeId(0), NodeId(1), EdgeType::kInter));  // same pair, other type
  repeated.push_back(MakeEdge(NodeId(2), NodeId(2), EdgeType::kIntra));  // self loop: merged with I
  const auto a = Aggregate(h0, once, 1), b = Aggregate(h0, repeated, 1);
  EXPECT_FLOAT_EQ(a[1](0, 0), 6.f);  // (3 + 6 + 9) / 3
  EXPECT_FLOAT_EQ(a[1](2, 0), 6.f);  // (3 + 9) / 2
  EXPECT_TRUE(a[1].isApprox(b[1]));
}

TEST(Aggregate, ZeroLayersAndErrors) {
  Matrix h0 = Matrix::Ones(2, 3);
  const auto out = Aggregate(h0, {}, 0);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].isApprox(h0));
  EXPECT_THROW(Aggregate(h0, {MakeEdge(NodeId(0), NodeId(2), EdgeType::kIntra)}, 1), Error);
  EXPECT_THROW(Aggregate(h0, {Edge{NodeId(), NodeId(1), EdgeType::kIntra, 0.f}}, 1), Error);
  EXPECT_THROW(Aggregate(h0, {}, -1), Error);
  EXPECT_TRUE(Aggregate(Matrix(0, 4), {}, 2)[2].rows() == 0);
}

TEST(AggregateLayers, EqualsAggregateWithoutH0) {
  std::mt19937 rng(11);
  Matrix h0 = Matrix::Random(40, 24);
  NormalizeRows(h0);
  std::vector<Edge> edges;
  for (int k = 0; k < 90; ++k) {
    const int i = static_cast<int>(rng() % 40), j = static_cast<int>(rng() % 40);
    if (i != j) edges.push_back(MakeEdge(NodeId(i), NodeId(j), EdgeType::kIntra));
  }
  const auto full = Aggregate(h0, edges, 3);
  const auto above = AggregateLayers(h0, edges, 3);
  ASSERT_EQ(above.size(), 3u);
  for (int l = 0; l < 3; ++l) EXPECT_TRUE(above[l] == full[l + 1]) << "layer " << l + 1;  // bit-identical
  EXPECT_TRUE(AggregateLayers(h0, edges, 0).empty());
  EXPECT_THROW(AggregateLayers(h0, edges, -1), Error);
  EXPECT_THROW(AggregateLayers(h0, {MakeEdge(NodeId(0), NodeId(40), EdgeType::kIntra)}, 1), Error);
}

// Issue 26: a session's nodes aggregate over their own traversal only.
TEST(Aggregate, CrossSessionEdgesTakeNoPart) {
  Matrix h0 = Matrix::Random(4, 5);
  NormalizeRows(h0);
  const std::vector<Edge> own = {MakeEdge(NodeId(0), NodeId(1), EdgeType::kIntra),
                                 MakeEdge(NodeId(2), NodeId(3), EdgeType::kIntra)};
  std::vector<Edge> linked = own;
  linked.push_back(MakeEdge(NodeId(1), NodeId(2), EdgeType::kCrossSession, 0.9f, 20));
  const auto a = Aggregate(h0, own, 2), b = Aggregate(h0, linked, 2);
  for (int l = 0; l <= 2; ++l) EXPECT_EQ(a[l], b[l]) << "layer " << l;
}

}  // namespace
}  // namespace robohop
