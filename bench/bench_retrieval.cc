// Target: retrieval of 50 query segments against 100,000 map nodes x 384
// dims < 100 ms, one thread.
// BM_Index*: the retrieval index (localization/index.h, issue 28) at 100k and
// 1M synthetic nodes: build time (BM_IndexBuild), and a single frame's
// search (50 queries, top-1; BM_IndexSearch) with counters bytes_per_vector
// and recall_at_1 (against the exact search). Run with OMP_NUM_THREADS=1 for
// one thread, as the rest.
#include <map>
#include <utility>
#include <memory>
#include <random>
#include <string>

#include <benchmark/benchmark.h>

#include "robohop/localization/index.h"
#include "robohop/localization/retrieval.h"

namespace robohop::bench {
namespace {

Matrix RandomUnitRows(Eigen::Index rows, Eigen::Index cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = g(rng);
  NormalizeRows(m);
  return m;
}

void BM_Retrieve(benchmark::State& state) {
  const Matrix db = RandomUnitRows(state.range(1), 384, 1);
  const Matrix q = RandomUnitRows(state.range(0), 384, 2);
  for (auto _ : state) {
    auto hits = RetrieveBest(q, db);
    benchmark::DoNotOptimize(hits.data());
  }
}
BENCHMARK(BM_Retrieve)->Args({50, 100000})->Unit(benchmark::kMillisecond);

// Descriptors of places seen again: unit rows around 1 centre per 50 rows
// (a frame's worth), as the synthetic map's persistent tracks are.
Matrix ClusteredUnitRows(Eigen::Index rows, Eigen::Index cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  const Eigen::Index clusters = std::max<Eigen::Index>(1, rows / 50);
  const Matrix centres = RandomUnitRows(clusters, cols, seed + 100);
  std::uniform_int_distribution<Eigen::Index> pick(0, clusters - 1);
  Matrix m(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r) {
    const Eigen::Index c = pick(rng);
    for (Eigen::Index d = 0; d < cols; ++d) m(r, d) = centres(c, d) + 0.1f * g(rng);
  }
  NormalizeRows(m);
  return m;
}

constexpr Eigen::Index kIndexDim = 64;
const char* const kFactories[] = {"exact", "HNSW32", "IVF1024,SQ8", "IVF4096_HNSW32,SQfp16"};

localization::IndexOptions IndexOptionsOf(int factory) {
  localization::IndexOptions o{.nprobe = 16, .ef_search = 128};
  o.method = kFactories[factory];
  return o;
}

// One database per size, shared by the cases (1M x 64 floats: 256 MB).
const Matrix& Database(Eigen::Index rows) {
  static std::map<Eigen::Index, std::unique_ptr<Matrix>> cache;
  auto& m = cache[rows];
  if (!m) m = std::make_unique<Matrix>(ClusteredUnitRows(rows, kIndexDim, 11));
  return *m;
}

// Queries near database rows (a frame's segments seen again).
Matrix QueriesNear(const Matrix& db, Eigen::Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  std::uniform_int_distribution<Eigen::Index> pick(0, db.rows() - 1);
  Matrix q(n, db.cols());
  for (Eigen::Index r = 0; r < n; ++r) {
    const Eigen::Index at = pick(rng);
    for (Eigen::Index d = 0; d < db.cols(); ++d) q(r, d) = db(at, d) + 0.05f * g(rng);
  }
  NormalizeRows(q);
  return q;
}

// The index BM_IndexBuild built last, for BM_IndexSearch (built there
// when BM_IndexBuild did not run).
std::map<std::pair<Eigen::Index, int>, std::unique_ptr<localization::RetrievalIndex>>& Built() {
  static std::map<std::pair<Eigen::Index, int>, std::unique_ptr<localization::RetrievalIndex>> built;
  return built;
}

// Args: {nodes, factory (0 exact, 1 HNSW32, 2 IVF1024,SQ8, 3 IVF4096_HNSW32,SQfp16)}.
void BM_IndexBuild(benchmark::State& state) {
  if (state.range(1) > 0 && !localization::RetrievalIndex::HasFaiss()) return state.SkipWithError("no FAISS");
  const Matrix& db = Database(state.range(0));
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto index = std::make_unique<localization::RetrievalIndex>(
        localization::RetrievalIndex::Build(db, IndexOptionsOf(static_cast<int>(state.range(1)))));
    bytes = index->MemoryBytes();
    state.PauseTiming();
    Built()[{state.range(0), static_cast<int>(state.range(1))}] = std::move(index);
    state.ResumeTiming();
  }
  state.SetLabel(kFactories[state.range(1)]);
  state.counters["bytes_per_vector"] = static_cast<double>(bytes) / static_cast<double>(db.rows());
}

void BM_IndexSearch(benchmark::State& state) {
  if (state.range(1) > 0 && !localization::RetrievalIndex::HasFaiss()) return state.SkipWithError("no FAISS");
  const Matrix& db = Database(state.range(0));
  auto& cached = Built()[{state.range(0), static_cast<int>(state.range(1))}];
  if (!cached)
    cached = std::make_unique<localization::RetrievalIndex>(
        localization::RetrievalIndex::Build(db, IndexOptionsOf(static_cast<int>(state.range(1)))));
  const localization::RetrievalIndex& index = *cached;
  const Matrix frame = QueriesNear(db, 50, 12);
  for (auto _ : state) {
    auto hits = index.Search(frame, 1);
    benchmark::DoNotOptimize(hits.data());
  }
  // Recall@1 against the exact search, on 1000 other queries.
  const Matrix queries = QueriesNear(db, 1000, 13);
  const auto truth = RetrieveBest(queries, db);
  const auto hits = index.Search(queries, 1);
  int same = 0;
  for (std::size_t q = 0; q < hits.size(); ++q) same += !hits[q].empty() && hits[q][0].index == truth[q].index;
  state.SetLabel(kFactories[state.range(1)]);
  state.counters["recall_at_1"] = same / 1000.0;
  state.counters["bytes_per_vector"] = static_cast<double>(index.MemoryBytes()) / static_cast<double>(db.rows());
}
BENCHMARK(BM_IndexBuild)
    ->ArgsProduct({{100000, 1000000}, {0, 1, 2, 3}})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
BENCHMARK(BM_IndexSearch)->ArgsProduct({{100000, 1000000}, {0, 1, 2, 3}})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace robohop::bench
