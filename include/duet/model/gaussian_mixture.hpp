// Gaussian mixture model on reduced pose vectors, fitted by EM with k-means++ initialisation,
// the number of components given or chosen by BIC (thesis §4.3.2; BIC is beyond
// the thesis). The HMM initialises its states from fit_gaussian_mixture.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "duet/model/gaussian.hpp"

namespace duet {

/// Options of fit_gaussian_mixture. `components` is the thesis's M (12 for one sequence, ~60
/// for 1600 frames). EM stops when the log-likelihood (natural log, summed over frames)
/// improves by less than `tolerance` × max(1, |log L|), or after `max_iterations` E/M steps.
/// `seed` drives every random draw (k-means++ and re-seeding), through one std::mt19937_64.
struct MixtureOptions {
  int components = 12;
  CovarianceType covariance = CovarianceType::Full;
  CovarianceFloor floor;
  int max_iterations = 200;
  double tolerance = 1e-6;
  std::uint64_t seed = 1;

  /// Every problem ("components must be at least 1, got 0"): components ≥ 1,
  /// max_iterations ≥ 1, tolerance ≥ 0, floors ≥ 0.
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "mixture options: …" listing every problem.
  void validate() const;
};

/// p(x) = Σ_m w_m N(x; μ_m, Σ_m). Invariant: weights.size() == components.size() (= M),
/// weights ≥ 0 summing to 1, all components of the same dimension d. Frames are rows.
struct GaussianMixture {
  Eigen::VectorXd weights;
  std::vector<Gaussian> components;

  int size() const { return static_cast<int>(components.size()); }
  Eigen::Index dims() const { return components.empty() ? 0 : components.front().dims(); }

  /// Σ_t log p(x_t) over the rows of `frames` (natural log).
  double log_likelihood(const Eigen::Ref<const Eigen::MatrixXd>& frames) const;
  /// log p(x_t) for every row: a vector of frames.rows() values.
  Eigen::VectorXd frame_log_likelihoods(const Eigen::Ref<const Eigen::MatrixXd>& frames) const;
  /// R(t, m) = log P(component m | x_t): frames.rows() × M, each row log-sums to 0.
  Eigen::MatrixXd log_responsibilities(const Eigen::Ref<const Eigen::MatrixXd>& frames) const;
  /// Number of free parameters p: (M − 1) weights + M d means + M d (diagonal) or
  /// M d (d + 1) / 2 (full) covariance entries.
  std::int64_t free_parameters(CovarianceType type) const;
};

/// The result of EM. `log_likelihood_history[i]` is log L of the parameters after initialisation
/// (i = 0) and after the i-th iteration (iterations + 1 entries); it never decreases beyond
/// rounding (the floored M-step is the constrained maximiser and re-seeding only raises log L).
/// `events` lists what the fit had to do (e.g. "iteration 4: component 2 lost its weight; re-seeded
/// at frame 17").
struct MixtureFit {
  GaussianMixture mixture;
  std::vector<double> log_likelihood_history;
  int iterations = 0;
  bool converged = false;
  std::vector<std::string> events;
};

/// EM on the rows of `frames` (N × d). Throws InvalidArgument for bad options, NumericalError
/// for fewer frames than components, non-finite values, or no frames.
MixtureFit fit_gaussian_mixture(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                                const MixtureOptions& options);

/// One EM iteration in place: E-step (log-space responsibilities), M-step (weighted fits with
/// the covariance floor), then re-seeding of every component whose responsibilities sum to under
/// kLostComponentFrames: it moves to the worst-explained frame (lowest log p(x)), takes the
/// covariance of the component that best explains that frame, and the largest weight ε in
/// {1/M, 1/2M, …} that raises log L (log L is concave in ε, so one exists whenever any does); if
/// none does (e.g. identical frames) it stays at weight 0. Each re-seeding appends to `events`
/// (when given), naming `iteration`. Returns log L of `mixture` as it was before the step.
inline constexpr double kLostComponentFrames = 1e-6;
double em_step(const Eigen::Ref<const Eigen::MatrixXd>& frames, GaussianMixture& mixture,
               CovarianceType covariance, const CovarianceFloor& floor, int iteration = 0,
               std::vector<std::string>* events = nullptr);

/// `bic` holds (M, BIC) for each M in [k_min, k_max], BIC = −2 log L + p log N (smaller is
/// better); `best` is the fit with the smallest BIC (ties: fewer components). Every fit uses
/// `options` with `components` replaced by M, and the same seed.
struct BicChoice {
  MixtureFit best;
  std::vector<std::pair<int, double>> bic;
};
BicChoice fit_gaussian_mixture_bic(const Eigen::Ref<const Eigen::MatrixXd>& frames, int k_min,
                                   int k_max, MixtureOptions options);

/// k-means++ seeding (Arthur & Vassilvitskii 2007): the first centre uniformly, each next one
/// with probability proportional to the squared distance to the nearest chosen centre. Returns
/// k row indices into `frames` (distinct whenever the frames have ≥ k distinct rows).
std::vector<int> kmeans_plus_plus_centres(const Eigen::Ref<const Eigen::MatrixXd>& frames, int k,
                                          std::mt19937_64& rng);

/// Lloyd's k-means from the given centres (k × d): at most `max_iterations` assignment/update
/// rounds, stopping when no assignment changes. Returns the label of each frame; `centres` is
/// updated in place. An empty cluster keeps its previous centre.
std::vector<int> kmeans(const Eigen::Ref<const Eigen::MatrixXd>& frames, Eigen::MatrixXd& centres,
                        int max_iterations = 100);

}  // namespace duet
