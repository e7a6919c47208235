#include "robohop/localization/index.h"

#include <functional>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/localization/retrieval.h"
#include "robohop/testing/testing.h"

namespace robohop::localization {
namespace {

// `rows` unit vectors around `clusters` random unit centres (noise `sigma`
// per coordinate), as descriptors of repeated places are.
Matrix Clustered(Eigen::Index rows, Eigen::Index dim, int clusters, float sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  Matrix centres(clusters, dim);
  for (Eigen::Index i = 0; i < centres.size(); ++i) centres.data()[i] = g(rng);
  NormalizeRows(centres);
  std::uniform_int_distribution<int> pick(0, clusters - 1);
  Matrix m(rows, dim);
  for (Eigen::Index r = 0; r < rows; ++r) {
    const int c = pick(rng);
    for (Eigen::Index d = 0; d < dim; ++d) m(r, d) = centres(c, d) + sigma * g(rng);
  }
  NormalizeRows(m);
  return m;
}

using ::robohop::testing::ErrorOf;  // testing/testing.h

// The fraction of queries whose first hit is exact's.
double RecallAt1(const RetrievalIndex& index, const Matrix& queries, const std::vector<RetrievalHit>& truth) {
  const auto hits = index.Search(queries, 1);
  int same = 0;
  for (std::size_t q = 0; q < hits.size(); ++q) same += !hits[q].empty() && hits[q][0].index == truth[q].index;
  return static_cast<double>(same) / static_cast<double>(hits.size());
}

TEST(RetrievalIndex, ExactIsRetrieveBestAndRetrieveTopK) {
  const Matrix data = Clustered(3000, 32, 40, 0.3f, 1), queries = Clustered(50, 32, 40, 0.3f, 2);
  const RetrievalIndex index = RetrievalIndex::Build(data, {.method = "exact"});
  EXPECT_EQ(index.Kind(), IndexKind::kExact);
  EXPECT_EQ(index.Size(), 3000u);
  EXPECT_EQ(index.Dim(), 32);
  EXPECT_EQ(index.MemoryBytes(), 3000u * 32 * sizeof(float));
  const auto best = RetrieveBest(queries, data);
  const auto hits = index.Search(queries, 5);
  std::vector<std::vector<float>> sims;
  const auto top = RetrieveTopK(queries, data, 0, data.rows(), 5, &sims);
  ASSERT_EQ(hits.size(), 50u);
  for (std::size_t q = 0; q < hits.size(); ++q) {
    ASSERT_EQ(hits[q].size(), 5u);
    EXPECT_EQ(hits[q][0].index, best[q].index);
    EXPECT_EQ(hits[q][0].similarity, best[q].similarity);
    for (std::size_t i = 0; i < 5; ++i) {
      EXPECT_EQ(hits[q][i].index, top[q][i]);
      EXPECT_EQ(hits[q][i].similarity, sims[q][i]);
    }
  }
  // More than it holds: all of them. Auto below the threshold is exact.
  EXPECT_EQ(RetrievalIndex::Build(data.topRows(3), {.method = "exact"}).Search(queries, 10)[0].size(), 3u);
  EXPECT_EQ(RetrievalIndex::Build(data, {.auto_threshold_nodes = 3001}).Kind(), IndexKind::kExact);
  EXPECT_EQ(RetrievalIndex::Build(Matrix(0, 32), {.method = "exact"}).Search(queries, 1)[0].size(), 0u);
  EXPECT_EQ(RetrievalIndex::Build(Matrix(0, 32), {.auto_threshold_nodes = 0}).Kind(), IndexKind::kExact);
}

TEST(RetrievalIndex, FaissHnswAndIvfRecallAtOneAgainstExact) {
  if (!RetrievalIndex::HasFaiss()) GTEST_SKIP() << "built without FAISS (libfaiss-dev)";
  // Queries drawn as the rows are (not rows of the set): within a cluster
  // the best row is a near tie, the hard case for approximate search, which
  // needs its search depth (ef_search, nprobe) above the defaults here.
  const Matrix data = Clustered(20000, 64, 200, 0.08f, 3), queries = Clustered(500, 64, 200, 0.08f, 4);
  const auto truth = RetrieveBest(queries, data);
  for (const char* factory : {"HNSW32", "IVF256,Flat", "IVF256,SQ8", "IVF256_HNSW32,SQfp16"}) {
    const RetrievalIndex index =
        RetrievalIndex::Build(data, {.method = factory, .nprobe = 32, .ef_search = 512});
    EXPECT_EQ(index.Kind(), IndexKind::kFaiss);
    EXPECT_EQ(index.Factory(), factory);
    EXPECT_EQ(index.Size(), 20000u);
    EXPECT_GT(index.MemoryBytes(), 0u);
    const double recall = RecallAt1(index, queries, truth);
    std::printf("recall@1 %s %.3f\n", factory, recall);
    EXPECT_GE(recall, 0.95) << factory;
    const auto hits = index.Search(queries.topRows(3), 4);
    for (const auto& h : hits) {
      ASSERT_EQ(h.size(), 4u) << factory;
      for (std::size_t i = 1; i < h.size(); ++i) EXPECT_GE(h[i - 1].similarity, h[i].similarity - 1e-3f);
    }
  }
  EXPECT_EQ(RetrievalIndex::Build(data, {.auto_threshold_nodes = 20000}).Kind(), IndexKind::kFaiss);
}

TEST(RetrievalIndex, SerializedAndLoadedItSearchesAlike) {
  const Matrix data = Clustered(4000, 64, 50, 0.1f, 5), queries = Clustered(60, 64, 50, 0.1f, 6);
  std::vector<IndexOptions> kinds = {{.method = "exact"}};
  if (RetrievalIndex::HasFaiss()) {
    kinds.push_back({.method = "HNSW32", .ef_search = 64});
    kinds.push_back({.method = "IVF64,SQ8", .nprobe = 8});
  }
  for (const IndexOptions& o : kinds) {
    const RetrievalIndex index = RetrievalIndex::Build(data, o);
    const std::vector<std::uint8_t> bytes = index.Serialize();
    const RetrievalIndex back = RetrievalIndex::Load(bytes, data, o, "index.bin");
    EXPECT_EQ(back.Kind(), index.Kind());
    EXPECT_EQ(back.Factory(), index.Factory());
    EXPECT_EQ(back.Size(), index.Size());
    EXPECT_EQ(back.Dim(), index.Dim());
    EXPECT_EQ(back.DataChecksum(), DataChecksum(data));
    const auto a = index.Search(queries, 5), b = back.Search(queries, 5);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t q = 0; q < a.size(); ++q) {
      ASSERT_EQ(a[q].size(), b[q].size()) << o.method;
      for (std::size_t i = 0; i < a[q].size(); ++i) {
        EXPECT_EQ(a[q][i].index, b[q][i].index) << o.method;
        EXPECT_EQ(a[q][i].similarity, b[q][i].similarity) << o.method;
      }
    }
    EXPECT_EQ(back.Serialize(), bytes) << o.method;
  }
}

TEST(RetrievalIndex, CorruptForeignAndOtherMatricesBytesAreRefusedNamingTheRule) {
  const Matrix data = Clustered(500, 16, 10, 0.1f, 7);
  const RetrievalIndex index = RetrievalIndex::Build(data, {.method = "exact"});
  const std::vector<std::uint8_t> bytes = index.Serialize();
  auto load = [&](std::vector<std::uint8_t> b) {
    return ErrorOf([&] { RetrievalIndex::Load(b, {}, "idx.bin"); });
  };
  EXPECT_EQ(load({}), "idx.bin: not a robohop retrieval index: cut short in its magic (0 bytes)");
  EXPECT_EQ(load({'{', '}', 0, 0, 0, 0, 0, 0, 0, 0}), "idx.bin: not a robohop retrieval index (no \"RHINDEX\" magic)");
  std::vector<std::uint8_t> v = bytes;
  v[8] = 9;  // version
  EXPECT_EQ(load(v), "idx.bin: retrieval index version 9 (this robohop reads 1)");
  v = bytes;
  v.back() ^= 1;  // a bit of a row
  EXPECT_EQ(load(v), "idx.bin: retrieval index corrupt: its payload does not match its checksum");
  v = bytes;
  v.resize(v.size() - 4);
  EXPECT_NE(load(v).find("idx.bin: retrieval index cut short or overlong"), std::string::npos) << load(v);
  v = bytes;
  v.resize(20);
  EXPECT_EQ(load(v), "idx.bin: not a robohop retrieval index: cut short in its dimension (20 bytes)");
  // An index of another matrix: of another size, or the same size and other rows.
  const Matrix other = Clustered(500, 16, 10, 0.1f, 8);
  EXPECT_EQ(ErrorOf([&] { RetrievalIndex::Load(bytes, other.topRows(499), {}, "idx.bin"); }),
            "idx.bin: an index of another matrix: it indexes 500 rows of dimension 16, the matrix has 499 of 16");
  EXPECT_NE(ErrorOf([&] { RetrievalIndex::Load(bytes, other, {}, "idx.bin"); })
                .find("idx.bin: an index of another matrix: 500 rows of dimension 16 as the matrix, but other values"),
            std::string::npos);
  EXPECT_EQ(ErrorOf([&] { RetrievalIndex::Load(bytes, data, {}, "idx.bin"); }), "");
}

TEST(RetrievalIndex, BadOptionsAndInputsAreNamed) {
  const Matrix data = Clustered(300, 8, 5, 0.1f, 9);
  EXPECT_EQ(ErrorOf([&] { RetrievalIndex::Build(data, {.nprobe = 0}); }),
            "retrieval index options: nprobe must be in [1, 65536], got 0");
  EXPECT_EQ(ErrorOf([&] { RetrievalIndex::Build(data, {.ef_search = -3}); }),
            "retrieval index options: ef_search must be in [1, 65536], got -3");
  EXPECT_EQ(ErrorOf([&] { RetrievalIndex::Build(data, {.auto_threshold_nodes = -1}); }),
            "retrieval index options: auto_threshold_nodes must be >= 0, got -1");
  EXPECT_EQ(ErrorOf([&] { RetrievalIndex::Build(data, {.method = ""}); }),
            "retrieval index options: method must be auto, exact or a FAISS factory string (e.g. HNSW32), got ''");
  EXPECT_EQ(fields::Names<IndexOptions>(), (std::vector<std::string>{"method", "nprobe", "ef_search",
                                                                     "auto_threshold_nodes", "stored"}));
  Matrix raw = data;
  raw(7, 0) += 1.f;
  EXPECT_NE(ErrorOf([&] { RetrievalIndex::Build(raw, {.method = "exact"}); })
                .find("retrieval index: row 7 has norm"),
            std::string::npos);
  const RetrievalIndex index = RetrievalIndex::Build(data, {.method = "exact"});
  EXPECT_EQ(ErrorOf([&] { index.Search(Matrix(2, 9), 1); }), "retrieval index: queries of 9 columns for an index of 8");
  EXPECT_EQ(ErrorOf([&] { index.Search(data, 0); }), "retrieval index: k must be >= 1");
  if (!RetrievalIndex::HasFaiss()) return;
  const std::string bad = ErrorOf([&] { RetrievalIndex::Build(data, {.method = "HNSWx,?"}); });
  EXPECT_EQ(bad.rfind("retrieval index options: method 'HNSWx,?': FAISS cannot build it for 300 rows of 8 columns: ", 0),
            0u)
      << bad;
}

}  // namespace
}  // namespace robohop::localization
