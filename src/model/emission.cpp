#include "duet/model/emission.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <utility>

#include "duet/core/parallel.hpp"
#include "duet/io/error.hpp"
#include "duet/model/model_file.hpp"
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

std::vector<std::string> EmissionRefitOptions::problems() const {
  std::vector<std::string> p;
  if (!(floor.eigenvalue_floor >= 0.0))
    p.push_back(
        fmt::format("covariance eigenvalue_floor must be ≥ 0, got {}", floor.eigenvalue_floor));
  if (!(floor.relative_floor >= 0.0))
    p.push_back(fmt::format("covariance relative_floor must be ≥ 0, got {}", floor.relative_floor));
  if (floor.eigenvalue_floor <= 0.0 && floor.relative_floor <= 0.0)
    p.push_back(
        fmt::format("covariance floor must not be zero (covariances could become singular), got "
                    "eigenvalue_floor {} and relative_floor {}",
                    floor.eigenvalue_floor, floor.relative_floor));
  if (!(min_state_occupancy >= 0.0))
    p.push_back(fmt::format("min_state_occupancy must be ≥ 0, got {}", min_state_occupancy));
  if (threads < 0) p.push_back(fmt::format("threads must be ≥ 0, got {}", threads));
  return p;
}

void EmissionRefitOptions::validate() const {
  throw_problems("invalid emission refit options", problems());
}

std::vector<Eigen::Index> GaussianEmission::refit(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                                                  const Eigen::Ref<const Eigen::MatrixXd>& gamma,
                                                  const EmissionRefitOptions& options) {
  options.validate();
  const Eigen::Index n = states();
  if (gamma.cols() != n) throw DimensionError("posterior columns (states)", n, gamma.cols());
  if (gamma.rows() != frames.rows()) {
    throw DimensionError("posterior rows (frames)", frames.rows(), gamma.rows());
  }
  const Eigen::Index T = frames.rows();
  const Eigen::Index d = dims();
  const bool diagonal = type_ == CovarianceType::Diagonal;
  // All weighted moments of all states as one product (the M-step as matrix products):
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

nlohmann::json GaussianEmission::to_json() const {
  Eigen::MatrixXd means(states(), dims());
  nlohmann::json covariances = nlohmann::json::array();
  for (Eigen::Index j = 0; j < states(); ++j) {
    means.row(j) = state(j).mean().transpose();
    covariances.push_back(matrix_to_json(state(j).covariance()));
  }
  return {{"covariance", type_ == CovarianceType::Full ? "full" : "diagonal"},
          {"means", matrix_to_json(means)},
          {"covariances", std::move(covariances)}};
}

GaussianEmission GaussianEmission::from_json(const nlohmann::json& j, const std::string& where,
                                             const std::string& source) {
  auto fail = [&](const std::string& expected) {
    return ParseError(source, FileLocation::nowhere(), expected);
  };
  if (!j.is_object()) throw fail(fmt::format("{}: an object holding the Gaussian states", where));
  for (const char* key : {"covariance", "means", "covariances"}) {
    if (!j.contains(key)) throw fail(fmt::format("key {}.{}", where, key));
  }
  const nlohmann::json& type_json = j.at("covariance");
  const std::string type_name = type_json.is_string() ? type_json.get<std::string>() : "";
  if (type_name != "full" && type_name != "diagonal") {
    throw fail(fmt::format("{}.covariance \"full\" or \"diagonal\"", where));
  }
  const Eigen::MatrixXd means = matrix_from_json(j.at("means"), where + ".means", source);
  const nlohmann::json& covariances = j.at("covariances");
  const Eigen::Index n = means.rows();
  const Eigen::Index d = means.cols();
  if (n == 0 || d == 0) throw fail(fmt::format("{}.means: at least one state of ≥ 1 dims", where));
  if (!covariances.is_array() || static_cast<Eigen::Index>(covariances.size()) != n) {
    throw fail(fmt::format("{}.covariances: one matrix per state ({})", where, n));
  }
  std::vector<Gaussian> gaussians;
  gaussians.reserve(static_cast<std::size_t>(n));
  for (Eigen::Index s = 0; s < n; ++s) {
    const std::string key = fmt::format("{}.covariances[{}]", where, s);
    Eigen::MatrixXd covariance =
        matrix_from_json(covariances[static_cast<std::size_t>(s)], key, source);
    if (covariance.rows() != d || covariance.cols() != d) {
      throw fail(fmt::format("{} of size {}×{}", key, d, d));
    }
    try {
      gaussians.emplace_back(means.row(s).transpose(), std::move(covariance));
    } catch (const NumericalError&) {
      throw fail(key + " positive definite");
    }
  }
  return GaussianEmission(std::move(gaussians),
                          type_name == "full" ? CovarianceType::Full : CovarianceType::Diagonal);
}

}  // namespace duet
