// Grey-scale erosion (thesis §7.2, the top-hat): van Herk / Gil–Werman O(n) against the
// straightforward O(n L) running minimum, over curve lengths and element lengths; and the whole
// top-hat.
#include <benchmark/benchmark.h>

#include <random>

#include "duet/segment/morphology.hpp"

namespace {

Eigen::VectorXd random_curve(Eigen::Index n) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 10.0);
  Eigen::VectorXd f(n);
  for (Eigen::Index t = 0; t < n; ++t) f(t) = g(rng);
  return f;
}

void BM_ErodeVanHerk(benchmark::State& state) {
  const Eigen::VectorXd f = random_curve(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(duet::erode(f, static_cast<int>(state.range(1))));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
void BM_ErodeNaive(benchmark::State& state) {
  const Eigen::VectorXd f = random_curve(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(duet::naive::erode(f, static_cast<int>(state.range(1))));
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
void BM_TopHat(benchmark::State& state) {
  const Eigen::VectorXd f = random_curve(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(duet::top_hat(f, static_cast<int>(state.range(1))));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void sizes(benchmark::internal::Benchmark* b) {
  for (long n : {1000L, 100000L}) {
    for (long length : {5L, 15L, 61L}) b->Args({n, length});
  }
}

}  // namespace

BENCHMARK(BM_ErodeVanHerk)->Apply(sizes);
BENCHMARK(BM_ErodeNaive)->Apply(sizes);
BENCHMARK(BM_TopHat)->Apply(sizes);
BENCHMARK_MAIN();
