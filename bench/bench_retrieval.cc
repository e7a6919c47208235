// Target: retrieval of 50 query segments against 100,000 map nodes x 384
// dims < 100 ms, one thread.
#include <random>

#include <benchmark/benchmark.h>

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

}  // namespace
}  // namespace robohop::bench
