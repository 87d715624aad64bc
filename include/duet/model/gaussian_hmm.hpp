// The Gaussian HMM of the motion model and Baum–Welch training on many sequences at once
// (thesis §4.3.3–4.3.4): λ = (A, B, π) with one Gaussian a state, log-likelihood,
// posteriors, Viterbi, sampling, and conversion to and from the model file's JSON.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "duet/model/emission.hpp"
#include "duet/model/gaussian.hpp"
#include "duet/model/hmm_kernels.hpp"

namespace duet {

enum class HmmInitialisation {
  Mixture,  // states = components of a GMM fitted to all frames (thesis §4.3.2–4.3.3)
  KMeans,   // states = k-means++ / Lloyd clusters, one Gaussian fitted to each
};

/// One Baum–Welch iteration, reported to the progress callback.
struct BaumWelchProgress {
  int iteration = 0;  // 0 = the initial model
  int max_iterations = 0;
  double log_likelihood = 0;  // log P(O | λ) of the parameters before this iteration's M-step
};

/// Options of Baum–Welch (and of GaussianHmm::train, which adds the initialisation).
/// Convergence: training stops when the log-likelihood (natural log, summed over all frames)
/// improves by less than `tolerance` × (total frames), i.e. `tolerance` is in nats per frame,
/// or after `max_iterations` M-steps.
struct BaumWelchOptions {
  int max_iterations = 100;
  double tolerance = 1e-5;
  /// Threads over sequences; the result is bit-identical for every value (0 = all cores).
  int threads = 1;
  /// Re-estimate the emissions (false: emissions fixed, only A and π are re-estimated — the
  /// dual and combined models use this).
  bool update_emissions = true;
  bool update_transitions = true;
  bool update_initial = true;
  /// After each M-step every transition probability is raised to at least this and rows are
  /// renormalised. Default 0: no floor (exact EM; a zero transition stays zero).
  double transition_floor = 0.0;
  /// Covariance regulariser and lost-state threshold of the emission refit.
  EmissionRefitOptions refit;
  /// Seed of the only random choice made while training (which frames re-seed a lost state).
  std::uint64_t seed = 1;
  /// Called after each E-step (in the calling thread). Library code never prints.
  std::function<void(const BaumWelchProgress&)> progress;

  /// Every problem ("max_iterations must be ≥ 0, got -1"): max_iterations, tolerance and
  /// threads ≥ 0, transition_floor in [0, 1), the refit's (EmissionRefitOptions::problems).
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "invalid Baum-Welch options: …" listing every problem.
  void validate() const;
};

/// A state that lost its frames during training and was re-seeded.
struct ReseedEvent {
  int iteration = 0;  // the M-step (1-based) that found the state empty
  Eigen::Index state = 0;
  double occupancy = 0.0;  // Σ_t γ_t(state) it had
  Eigen::Index frame = 0;  // index (over all sequences, in order) of the worst-explained frame
};

/// What Baum–Welch did. log_likelihood[k] is log P(O | λ_k) summed over the sequences, λ_0 the
/// initial model and λ_k the model after k M-steps; the last entry belongs to the returned
/// model. It never decreases except at an iteration that re-seeded a state (see reseeds).
struct BaumWelchReport {
  std::vector<double> log_likelihood;
  int iterations = 0;  // M-steps done
  bool converged = false;
  std::vector<ReseedEvent> reseeds;
  /// Human-readable notes ("iteration 4: state 2 lost its frames (occupancy 0.3); re-seeded
  /// from frame 17").
  std::vector<std::string> events;
};

/// Baum–Welch on several sequences (each T_k × d, rows are frames) for any emission.
/// `initial` (n) and `transition` (n × n, row-stochastic) are updated in place. Work is split
/// over sequences with per-sequence results reduced in sequence order, so the result does not
/// depend on `options.threads`. Throws InvalidArgument (options, shapes) and NumericalError
/// (a sequence with probability zero, non-finite frames).
BaumWelchReport baum_welch(const std::vector<Eigen::MatrixXd>& sequences, Eigen::VectorXd& initial,
                           Eigen::MatrixXd& transition, Emission& emission,
                           const BaumWelchOptions& options);

/// Options of GaussianHmm::train: the model's size and covariance, its initialisation, and the
/// Baum–Welch options. `seed` of `baum_welch` also seeds the initialisation.
struct GaussianHmmOptions {
  int states = 12;
  CovarianceType covariance = CovarianceType::Full;
  HmmInitialisation initialisation = HmmInitialisation::Mixture;
  /// EM / Lloyd iterations of the initialising GMM or k-means.
  int initialisation_iterations = 50;
  BaumWelchOptions baum_welch;

  /// Every problem: states ≥ 1, initialisation_iterations ≥ 1, and those of `baum_welch`
  /// (named as there, without a prefix).
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "invalid HMM training options: …" listing every problem.
  void validate() const;
};

/// A sampled sequence: frames (T × d) and the hidden states that produced them (T).
struct HmmSample {
  Eigen::MatrixXd frames;
  Eigen::VectorXi states;
};

/// An n-state HMM with one Gaussian a state. Invariants: initial() is a probability vector (n),
/// transition() is row-stochastic n × n with A(i, j) = P(q_{t+1} = j | q_t = i) (thesis a_ij,
/// eq. 4.3.7), emission() has n states of dimension d. Frames are rows, in the units of the
/// training data (reduced PCA coordinates for the motion model).
class GaussianHmm {
 public:
  GaussianHmm() = default;
  /// Throws DimensionError / InvalidArgument when the parts disagree or are not stochastic.
  GaussianHmm(Eigen::VectorXd initial, Eigen::MatrixXd transition, GaussianEmission emission);

  /// Initialises from a GMM (or k-means) on all frames, then runs Baum–Welch. Throws
  /// InvalidArgument for bad options or frames of different widths, NumericalError for fewer
  /// frames than states or non-finite frames. `report` (optional) receives the history.
  static GaussianHmm train(const std::vector<Eigen::MatrixXd>& sequences,
                           const GaussianHmmOptions& options, BaumWelchReport* report = nullptr);
  /// Continues Baum–Welch from the current parameters.
  BaumWelchReport refine(const std::vector<Eigen::MatrixXd>& sequences,
                         const BaumWelchOptions& options);

  Eigen::Index states() const { return initial_.size(); }
  Eigen::Index dims() const { return emission_.dims(); }
  const Eigen::VectorXd& initial() const { return initial_; }
  const Eigen::MatrixXd& transition() const { return transition_; }
  const GaussianEmission& emission() const { return emission_; }
  Eigen::VectorXd log_initial() const;
  Eigen::MatrixXd log_transition() const;

  /// log P(O | λ) of one sequence (T × d); −∞ if impossible. DimensionError on a wrong width.
  double log_likelihood(const Eigen::Ref<const Eigen::MatrixXd>& sequence) const;
  /// Forward–backward result (γ, per-frame log-likelihoods, total) of one sequence.
  ForwardBackwardResult posteriors(const Eigen::Ref<const Eigen::MatrixXd>& sequence) const;
  /// The most probable state path.
  ViterbiPath viterbi(const Eigen::Ref<const Eigen::MatrixXd>& sequence) const;
  /// Draws `frames` frames (q_1 ~ π, q_{t+1} ~ A(q_t, ·), o_t ~ b_{q_t}) from `rng`.
  HmmSample sample(Eigen::Index frames, std::mt19937_64& rng) const;

  /// {"type": "gaussian_hmm", "states", "dims", "covariance": "full"|"diagonal", "initial",
  ///  "transition", "means" (n × d), "covariances" (list of d × d)} via matrix_to_json.
  nlohmann::json to_json() const;
  /// Throws ParseError (naming `source` and the key) for a malformed or inconsistent body.
  static GaussianHmm from_json(const nlohmann::json& j, const std::string& source = "model");

 private:
  Eigen::VectorXd initial_;
  Eigen::MatrixXd transition_;
  GaussianEmission emission_;
};

}  // namespace duet
