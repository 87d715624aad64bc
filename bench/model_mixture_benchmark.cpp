// One EM iteration of the Gaussian mixture (duet::em_step) against a straightforward baseline
// (explicit inverse, one frame and one component at a time) in the same binary, at the thesis
// sizes (1600 frames in 7 dimensions, 12 and 60 components) and a corpus size (10k frames).
#include <benchmark/benchmark.h>

#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <random>

#include "duet/model/gaussian_mixture.hpp"

namespace {

Eigen::MatrixXd clustered_frames(Eigen::Index n, Eigen::Index d, int clusters) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd centres(clusters, d);
  for (Eigen::Index i = 0; i < centres.size(); ++i) centres.data()[i] = 20.0 * normal(rng);
  Eigen::MatrixXd frames(n, d);
  for (Eigen::Index t = 0; t < n; ++t) {
    for (Eigen::Index j = 0; j < d; ++j) frames(t, j) = centres(t % clusters, j) + normal(rng);
  }
  return frames;
}

duet::GaussianMixture starting_mixture(const Eigen::MatrixXd& frames, int components) {
  duet::MixtureOptions options;
  options.components = components;
  options.max_iterations = 1;
  return duet::fit_gaussian_mixture(frames, options).mixture;
}

// The textbook loop: densities from an explicit inverse and determinant, responsibilities
// normalised per frame, M-step by accumulation. Same maths as em_step, none of its structure.
void baseline_em_step(const Eigen::MatrixXd& x, Eigen::VectorXd& w,
                      std::vector<Eigen::VectorXd>& mu, std::vector<Eigen::MatrixXd>& sigma) {
  const Eigen::Index n = x.rows();
  const Eigen::Index d = x.cols();
  const auto m_count = static_cast<Eigen::Index>(mu.size());
  std::vector<Eigen::MatrixXd> inverse(mu.size());
  std::vector<double> log_norm(mu.size());
  for (std::size_t m = 0; m < mu.size(); ++m) {
    inverse[m] = sigma[m].inverse();
    log_norm[m] = -0.5 * (d * std::log(2.0 * std::numbers::pi) + std::log(sigma[m].determinant()));
  }
  Eigen::MatrixXd r(n, m_count);
  for (Eigen::Index t = 0; t < n; ++t) {
    double best = -INFINITY;
    for (Eigen::Index m = 0; m < m_count; ++m) {
      const Eigen::VectorXd diff = x.row(t).transpose() - mu[m];
      r(t, m) = std::log(w(m)) + log_norm[m] - 0.5 * diff.dot(inverse[m] * diff);
      best = std::max(best, r(t, m));
    }
    double sum = 0.0;
    for (Eigen::Index m = 0; m < m_count; ++m) sum += std::exp(r(t, m) - best);
    for (Eigen::Index m = 0; m < m_count; ++m) r(t, m) = std::exp(r(t, m) - best) / sum;
  }
  for (Eigen::Index m = 0; m < m_count; ++m) {
    const double count = r.col(m).sum();
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(d);
    for (Eigen::Index t = 0; t < n; ++t) mean += r(t, m) * x.row(t).transpose();
    mean /= count;
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(d, d);
    for (Eigen::Index t = 0; t < n; ++t) {
      const Eigen::VectorXd diff = x.row(t).transpose() - mean;
      cov += r(t, m) * diff * diff.transpose();
    }
    mu[m] = mean;
    sigma[m] = cov / count + 1e-6 * Eigen::MatrixXd::Identity(d, d);
    w(m) = count / static_cast<double>(n);
  }
}

void BM_EmStep(benchmark::State& state) {
  const Eigen::MatrixXd frames =
      clustered_frames(state.range(0), 7, static_cast<int>(state.range(1)));
  const duet::GaussianMixture start = starting_mixture(frames, static_cast<int>(state.range(1)));
  for (auto _ : state) {
    duet::GaussianMixture mixture = start;
    benchmark::DoNotOptimize(
        duet::em_step(frames, mixture, duet::CovarianceType::Full, duet::CovarianceFloor{}));
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.range(0)),
                                                  benchmark::Counter::kIsIterationInvariantRate);
}

void BM_BaselineEmStep(benchmark::State& state) {
  const Eigen::MatrixXd frames =
      clustered_frames(state.range(0), 7, static_cast<int>(state.range(1)));
  const duet::GaussianMixture start = starting_mixture(frames, static_cast<int>(state.range(1)));
  for (auto _ : state) {
    Eigen::VectorXd w = start.weights;
    std::vector<Eigen::VectorXd> mu;
    std::vector<Eigen::MatrixXd> sigma;
    for (const auto& g : start.components) {
      mu.push_back(g.mean());
      sigma.push_back(g.covariance());
    }
    baseline_em_step(frames, w, mu, sigma);
    benchmark::DoNotOptimize(w.data());
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.range(0)),
                                                  benchmark::Counter::kIsIterationInvariantRate);
}

BENCHMARK(BM_EmStep)
    ->Args({1600, 12})
    ->Args({1600, 60})
    ->Args({10000, 60})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BaselineEmStep)
    ->Args({1600, 12})
    ->Args({1600, 60})
    ->Args({10000, 60})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
