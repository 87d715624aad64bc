#include "duet/model/emission.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <utility>

#include "duet/io/error.hpp"
#include "duet/io/parallel.hpp"
#include "simd_kernels.hpp"

namespace duet {

Eigen::MatrixXd Emission::log_likelihoods(const Eigen::Ref<const Eigen::MatrixXd>& frames) const {
  Eigen::MatrixXd out(frames.rows(), states());
  log_likelihoods(frames, out);
  return out;
}

GaussianEmission::GaussianEmission(std::vector<Gaussian> states, CovarianceType type)
    : states_(std::move(states)), type_(type) {
  if (states_.empty()) throw InvalidArgument("a Gaussian emission needs at least one state");
  for (std::size_t j = 1; j < states_.size(); ++j) {
    if (states_[j].dims() != states_.front().dims()) {
      throw InvalidArgument(fmt::format("Gaussian emission: state {} has {} dimensions, state 0 {}",
                                        j, states_[j].dims(), states_.front().dims()));
    }
  }
  whiten_all();
}

void GaussianEmission::whiten(Eigen::Index j) {
  const Gaussian& g = states_[static_cast<std::size_t>(j)];
  const Eigen::Index d = g.dims();
  // L⁻¹ by a triangular solve against I: the covariance floor bounds cond(Σ), so applying the
  // triangular inverse as a product is as accurate as solving with L frame by frame.
  const Eigen::MatrixXd inverse =
      g.cholesky_lower().triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(d, d));
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      whitening_.col(j).data(), d, d) = inverse;
  whitened_means_.col(j) = inverse * g.mean();
  log_norms_(j) =
      -0.5 * (static_cast<double>(d) * std::log(2.0 * std::numbers::pi) + g.log_determinant());
}

void GaussianEmission::whiten_all() {
  const Eigen::Index d = dims();
  whitening_.resize(d * d, states());
  whitened_means_.resize(d, states());
  log_norms_.resize(states());
  for (Eigen::Index j = 0; j < states(); ++j) whiten(j);
}

void GaussianEmission::log_likelihoods(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                                       Eigen::Ref<Eigen::MatrixXd> out) const {
  if (frames.cols() != dims()) throw DimensionError("frame dimensions", dims(), frames.cols());
  const Eigen::Index d = dims();
  const bool diagonal = type_ == CovarianceType::Diagonal;
  for (Eigen::Index j = 0; j < states(); ++j) {
    // A column of `out` is contiguous, so the kernel writes it directly.
    simd::whitened_log_density(frames.data(), frames.rows(), frames.outerStride(), d,
                               whitening_.col(j).data(), whitened_means_.col(j).data(),
                               log_norms_(j), diagonal, out.col(j).data());
  }
}

std::vector<Eigen::Index> GaussianEmission::refit(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                                                  const Eigen::Ref<const Eigen::MatrixXd>& gamma,
                                                  const EmissionRefitOptions& options) {
  const Eigen::Index n = states();
  if (gamma.cols() != n) throw DimensionError("posterior columns (states)", n, gamma.cols());
  if (gamma.rows() != frames.rows()) {
    throw DimensionError("posterior rows (frames)", frames.rows(), gamma.rows());
  }
  const Eigen::Index T = frames.rows();
  const Eigen::Index d = dims();
  const bool diagonal = type_ == CovarianceType::Diagonal;
  // All weighted moments of all states as one product (SPEC §4 M-step as matrix products):
  // F holds, per frame, y = o − s and the products y_k y_m (m ≤ k; only k = m when diagonal),
  // so S = F Γ gives Σ_t γ_t(j) y and Σ_t γ_t(j) y_k y_m for every state j at once. The shift s
  // (the mean frame) keeps the one-pass covariance S/N − ȳȳᵀ free of cancellation at the scale
  // of the data's offset; the regulariser then restores positive definiteness exactly as before.
  std::vector<std::pair<Eigen::Index, Eigen::Index>> pairs;
  for (Eigen::Index k = 0; k < d; ++k) {
    for (Eigen::Index m = diagonal ? k : 0; m <= k; ++m) pairs.emplace_back(k, m);
  }
  const Eigen::Index features = d + static_cast<Eigen::Index>(pairs.size());
  const Eigen::Index rows = (features + 7) / 8 * 8;
  const Eigen::RowVectorXd shift = frames.colwise().mean();
  // Frames in fixed chunks, each with its own partial sums added in chunk order afterwards: the
  // features never exist for all frames at once (memory stays small and is reused), and the
  // chunks, not the thread count, fix the order of every sum.
  constexpr Eigen::Index kChunk = 2048;
  const std::size_t chunks = static_cast<std::size_t>((T + kChunk - 1) / kChunk);
  const int workers = std::max(1, options.threads);
  std::vector<Eigen::MatrixXd> features_of(static_cast<std::size_t>(workers));
  std::vector<Eigen::MatrixXd> partial(chunks);
  parallel_for(chunks, workers, [&](std::size_t c, int worker) {
    const Eigen::Index t0 = static_cast<Eigen::Index>(c) * kChunk;
    const Eigen::Index length = std::min(kChunk, T - t0);
    Eigen::MatrixXd& F = features_of[static_cast<std::size_t>(worker)];
    F.resize(rows, kChunk);
    // Column u of F holds frame t0 + u's features, written contiguously.
    for (Eigen::Index u = 0; u < length; ++u) {
      double* f = F.col(u).data();
      for (Eigen::Index k = 0; k < d; ++k) f[k] = frames(t0 + u, k) - shift(k);
      for (std::size_t p = 0; p < pairs.size(); ++p) {
        f[d + static_cast<Eigen::Index>(p)] = f[pairs[p].first] * f[pairs[p].second];
      }
      for (Eigen::Index r = features; r < rows; ++r) f[r] = 0.0;
    }
    partial[c].setZero(rows, n);
    simd::outer_accumulate(F.data(), rows, gamma.data() + t0, gamma.outerStride(), 1, rows, n,
                           length, partial[c].data(), rows);
  });
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(rows, n);
  for (const Eigen::MatrixXd& p : partial) S += p;

  std::vector<char> lost(static_cast<std::size_t>(n), 0);
  // States are independent, so any thread count gives the same result.
  parallel_for(static_cast<std::size_t>(n), options.threads, [&](std::size_t j, int) {
    const Eigen::Index state = static_cast<Eigen::Index>(j);
    const double total = gamma.col(state).sum();
    if (!(total >= options.min_state_occupancy)) {
      lost[j] = 1;
      return;
    }
    if (!(total > 0.0) || !std::isfinite(total)) {
      throw NumericalError(fmt::format("cannot refit state {}: weights sum to {}", j, total));
    }
    const Eigen::VectorXd centred_mean = S.col(state).head(d) / total;
    Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(d, d);
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      const auto [k, m] = pairs[p];
      const double value =
          S(d + static_cast<Eigen::Index>(p), state) / total - centred_mean(k) * centred_mean(m);
      covariance(k, m) = value;
      covariance(m, k) = value;
    }
    states_[j] = Gaussian(shift.transpose() + centred_mean,
                          regularised_covariance(covariance, type_, options.floor));
    whiten(state);
  });
  std::vector<Eigen::Index> result;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (lost[static_cast<std::size_t>(j)]) result.push_back(j);
  }
  return result;
}

void GaussianEmission::reseed(Eigen::Index state, const Eigen::Ref<const Eigen::MatrixXd>& frames,
                              const EmissionRefitOptions& options) {
  states_[static_cast<std::size_t>(state)] =
      Gaussian::fit(frames, Eigen::VectorXd::Ones(frames.rows()), type_, options.floor);
  whiten(state);
}

std::unique_ptr<Emission> GaussianEmission::clone() const {
  return std::make_unique<GaussianEmission>(*this);
}

Eigen::VectorXd GaussianEmission::sample(Eigen::Index j, std::mt19937_64& rng) const {
  const Gaussian& g = states_[static_cast<std::size_t>(j)];
  // Box–Muller on 53-bit uniforms: portable across standard libraries, unlike
  // std::normal_distribution, so a seed gives the same sample everywhere.
  auto uniform = [&rng] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  Eigen::VectorXd z(g.dims());
  for (Eigen::Index k = 0; k < z.size(); ++k) {
    z(k) = std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * std::numbers::pi * uniform());
  }
  return g.mean() + g.cholesky_lower() * z;
}

}  // namespace duet
