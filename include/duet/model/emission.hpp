// The emission interface of every HMM (thesis §4.3.3; the dual model of §6.2, the combined model of
// §7.3): the log-density of each frame under each state, and re-estimation from weighted frames. As
// in mlpack's HMM<Distribution>, Baum–Welch and the kernels never know what the emission is.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "duet/model/gaussian.hpp"

namespace duet {

/// How an emission re-estimates itself from weighted frames (the M-step).
struct EmissionRefitOptions {
  /// The covariance regulariser applied to every refitted covariance (keeps Σ positive definite).
  CovarianceFloor floor;
  /// A state whose occupancy Σ_t γ_t(j) (expected frames) is below this is not refitted; it is
  /// returned as "lost" so the trainer can re-seed it.
  double min_state_occupancy = 1.0;
  /// Threads for refitting states in parallel (results do not depend on it).
  int threads = 1;

  /// Every problem ("min_state_occupancy must be ≥ 0, got -1"): the floor's eigenvalue_floor
  /// and relative_floor ≥ 0 and not both 0 (covariances could become singular),
  /// min_state_occupancy ≥ 0, threads ≥ 0.
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "invalid emission refit options: …" listing every problem.
  void validate() const;
};

/// b_j(o): the observation densities of an n-state HMM over d-dimensional frames.
/// Implementations must be safe to call const methods on from several threads at once.
class Emission {
 public:
  virtual ~Emission() = default;
  virtual Eigen::Index states() const = 0;
  virtual Eigen::Index dims() const = 0;
  /// out(t, j) = log b_j(o_t) for rows o_t of `frames` (T × d); out is T × n.
  virtual void log_likelihoods(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                               Eigen::Ref<Eigen::MatrixXd> out) const = 0;
  /// Re-estimates every state from `frames` (T × d) weighted by `gamma` (T × n, γ_t(j) ≥ 0).
  /// Returns the states left unchanged because their occupancy was below the minimum.
  virtual std::vector<Eigen::Index> refit(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                                          const Eigen::Ref<const Eigen::MatrixXd>& gamma,
                                          const EmissionRefitOptions& options) = 0;
  /// Replaces state `state` by a fit to the rows of `frames` (equal weights): re-seeding a state
  /// that lost its frames.
  virtual void reseed(Eigen::Index state, const Eigen::Ref<const Eigen::MatrixXd>& frames,
                      const EmissionRefitOptions& options) = 0;
  virtual std::unique_ptr<Emission> clone() const = 0;

  /// Convenience: the T × n matrix of log b_j(o_t).
  Eigen::MatrixXd log_likelihoods(const Eigen::Ref<const Eigen::MatrixXd>& frames) const;
};

/// One Gaussian per state: b_j(o) = N(o; μ_j, Σ_j), full or diagonal Σ (the thesis's model).
/// Invariant: every state has the same dimension d and a positive-definite Σ_j (d × d, in the
/// squared units of the frames); `covariance_type()` says how refit estimates Σ_j.
class GaussianEmission final : public Emission {
 public:
  GaussianEmission() = default;
  /// Throws InvalidArgument for no states or states of different dimensions.
  GaussianEmission(std::vector<Gaussian> states, CovarianceType type);

  Eigen::Index states() const override { return static_cast<Eigen::Index>(states_.size()); }
  Eigen::Index dims() const override { return states_.empty() ? 0 : states_.front().dims(); }
  CovarianceType covariance_type() const { return type_; }
  const Gaussian& state(Eigen::Index j) const { return states_[static_cast<std::size_t>(j)]; }
  const std::vector<Gaussian>& gaussians() const { return states_; }

  void log_likelihoods(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                       Eigen::Ref<Eigen::MatrixXd> out) const override;
  using Emission::log_likelihoods;
  std::vector<Eigen::Index> refit(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                                  const Eigen::Ref<const Eigen::MatrixXd>& gamma,
                                  const EmissionRefitOptions& options) override;
  void reseed(Eigen::Index state, const Eigen::Ref<const Eigen::MatrixXd>& frames,
              const EmissionRefitOptions& options) override;
  std::unique_ptr<Emission> clone() const override;

  /// One draw from state j's Gaussian: μ_j + L_j z, z ~ N(0, I) from `rng`.
  Eigen::VectorXd sample(Eigen::Index j, std::mt19937_64& rng) const;

  /// {"covariance": "full" | "diagonal", "means": n × d, "covariances": [n matrices d × d]},
  /// matrices as matrix_to_json. Every model file that holds Gaussian states embeds this object
  /// (the HMM's at its top level, the dual model's as "emission_a" and "emission_b").
  nlohmann::json to_json() const;
  /// The inverse of to_json; keys other than those three are ignored. Throws ParseError naming
  /// `source` and the key — `where` prefixes the key names ("hmm", "dual.emission_a") — for a
  /// missing key, an unknown covariance type, no states, a matrix of the wrong shape, or a
  /// covariance that is not positive definite.
  static GaussianEmission from_json(const nlohmann::json& j, const std::string& where,
                                    const std::string& source = "model");

 private:
  // Recomputes the whitening of state j (or of every state) after states_ changed.
  void whiten(Eigen::Index j);
  void whiten_all();

  std::vector<Gaussian> states_;
  CovarianceType type_ = CovarianceType::Full;
  // Derived from states_, for log_likelihoods: column j holds W_j = L_j⁻¹ (d × d, row-major),
  // c_j = W_j μ_j and log_norm_j = −½(d log 2π + log|Σ_j|), so log b_j(o) = log_norm_j −
  // ½‖W_j o − c_j‖² is one pass over the frames per state.
  Eigen::MatrixXd whitening_;       // d·d × n
  Eigen::MatrixXd whitened_means_;  // d × n
  Eigen::VectorXd log_norms_;       // n
};

}  // namespace duet
