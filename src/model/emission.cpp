#include "duet/model/emission.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "duet/io/error.hpp"
#include "duet/io/parallel.hpp"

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
}

void GaussianEmission::log_likelihoods(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                                       Eigen::Ref<Eigen::MatrixXd> out) const {
  if (frames.cols() != dims()) throw DimensionError("frame dimensions", dims(), frames.cols());
  // One triangular solve per state over all frames (Gaussian::log_density).
  for (Eigen::Index j = 0; j < states(); ++j) {
    states_[static_cast<std::size_t>(j)].log_density(frames, out.col(j));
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
  std::vector<char> lost(static_cast<std::size_t>(n), 0);
  // States are independent, so any thread count gives the same result.
  parallel_for(static_cast<std::size_t>(n), options.threads, [&](std::size_t j, int) {
    const auto column = gamma.col(static_cast<Eigen::Index>(j));
    if (!(column.sum() >= options.min_state_occupancy)) {
      lost[j] = 1;
      return;
    }
    states_[j] = Gaussian::fit(frames, column, type_, options.floor);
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
