#include "duet/model/gaussian_mixture.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "duet/io/error.hpp"
#include "duet/model/log_space.hpp"

namespace duet {
namespace {

constexpr int kInitialKmeansIterations = 50;

// A uniform draw in [0, 1) from the top 53 bits: unlike std::uniform_real_distribution its
// output is fixed by the standard generator alone, so a seed means the same on every platform.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

Eigen::Index uniform_index(std::mt19937_64& rng, Eigen::Index n) {
  return std::min<Eigen::Index>(n - 1, static_cast<Eigen::Index>(uniform01(rng) * n));
}

void check_frames(const Eigen::Ref<const Eigen::MatrixXd>& frames, int components,
                  const char* what) {
  if (frames.rows() == 0 || frames.cols() == 0) {
    throw NumericalError(
        fmt::format("{}: no frames to fit ({}×{})", what, frames.rows(), frames.cols()));
  }
  if (frames.rows() < components) {
    throw NumericalError(fmt::format("{}: {} frames are fewer than the {} components asked for",
                                     what, frames.rows(), components));
  }
  if (!frames.allFinite()) {
    for (Eigen::Index t = 0; t < frames.rows(); ++t) {
      if (!frames.row(t).allFinite()) {
        throw NumericalError(fmt::format("{}: frame {} has a non-finite value", what, t));
      }
    }
  }
}

// J(t, m) = log w_m + log N(x_t; μ_m, Σ_m); −∞ for a component of weight 0.
Eigen::MatrixXd log_joint(const GaussianMixture& mixture,
                          const Eigen::Ref<const Eigen::MatrixXd>& frames) {
  Eigen::MatrixXd joint(frames.rows(), mixture.size());
  for (int m = 0; m < mixture.size(); ++m) {
    if (mixture.weights(m) > 0.0) {
      mixture.components[static_cast<std::size_t>(m)].log_density(frames, joint.col(m));
      joint.col(m).array() += std::log(mixture.weights(m));
    } else {
      joint.col(m).setConstant(kLogZero);
    }
  }
  return joint;
}

Eigen::VectorXd row_log_sum_exp(const Eigen::MatrixXd& joint) {
  Eigen::VectorXd out(joint.rows());
  for (Eigen::Index t = 0; t < joint.rows(); ++t) out(t) = log_sum_exp(joint.row(t));
  return out;
}

// R(t, m) = J(t, m) − log p(x_t); also hands back log p(x_t), which the E-step needs too.
Eigen::MatrixXd log_responsibilities_of(const GaussianMixture& mixture,
                                        const Eigen::Ref<const Eigen::MatrixXd>& frames,
                                        Eigen::VectorXd& frame_log_p) {
  Eigen::MatrixXd joint = log_joint(mixture, frames);
  frame_log_p = row_log_sum_exp(joint);
  joint.colwise() -= frame_log_p;
  return joint;
}

// Re-seeds each lost component (see em_step in the header). `frame_log_p` is log p(x_t) under
// the mixture and is kept up to date as components are placed.
void reseed_lost_components(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                            GaussianMixture& mixture, const std::vector<int>& lost, int iteration,
                            std::vector<std::string>* events) {
  Eigen::VectorXd frame_log_p = mixture.frame_log_likelihoods(frames);
  const int components = mixture.size();
  for (const int m : lost) {
    Eigen::Index worst = 0;
    frame_log_p.minCoeff(&worst);
    // The component that best explains the worst frame lends its covariance: the local scale.
    int donor = -1;
    double donor_score = kLogZero;
    for (int j = 0; j < components; ++j) {
      if (mixture.weights(j) <= 0.0) continue;
      const double score = std::log(mixture.weights(j)) +
                           mixture.components[static_cast<std::size_t>(j)].log_density(
                               frames.row(worst).transpose());
      if (donor < 0 || score > donor_score) {
        donor = j;
        donor_score = score;
      }
    }
    Gaussian candidate(frames.row(worst).transpose(),
                       mixture.components[static_cast<std::size_t>(donor)].covariance());
    Eigen::VectorXd candidate_log_p(frames.rows());
    candidate.log_density(frames, candidate_log_p);

    const double before = frame_log_p.sum();
    double epsilon = 1.0 / components;
    bool placed = false;
    Eigen::VectorXd mixed(frames.rows());
    for (int halving = 0; halving < 60 && !placed; ++halving, epsilon *= 0.5) {
      const double keep = std::log1p(-epsilon);
      const double log_epsilon = std::log(epsilon);
      for (Eigen::Index t = 0; t < frames.rows(); ++t) {
        mixed(t) = log_add(keep + frame_log_p(t), log_epsilon + candidate_log_p(t));
      }
      if (mixed.sum() > before) {
        placed = true;
        break;
      }
    }
    if (placed) {
      mixture.weights *= 1.0 - epsilon;
      mixture.weights(m) = epsilon;
      mixture.components[static_cast<std::size_t>(m)] = std::move(candidate);
      frame_log_p = mixed;
    }
    if (events) {
      events->push_back(
          placed ? fmt::format("iteration {}: component {} lost its weight; re-seeded at frame {} "
                               "(the worst explained) with weight {:.3g}",
                               iteration, m, worst, epsilon)
                 : fmt::format("iteration {}: component {} lost its weight; no re-seeding raises "
                               "the likelihood (identical frames?), left at weight 0",
                               iteration, m));
    }
  }
}

GaussianMixture initial_mixture(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                                const MixtureOptions& options, std::vector<std::string>& events) {
  std::mt19937_64 rng(options.seed);
  const int components = options.components;
  const std::vector<int> seeds = kmeans_plus_plus_centres(frames, components, rng);
  Eigen::MatrixXd centres(components, frames.cols());
  for (int c = 0; c < components; ++c)
    centres.row(c) = frames.row(seeds[static_cast<std::size_t>(c)]);
  const std::vector<int> labels = kmeans(frames, centres, kInitialKmeansIterations);

  const Eigen::Index n = frames.rows();
  const Gaussian global =
      Gaussian::fit(frames, Eigen::VectorXd::Ones(n), options.covariance, options.floor);
  GaussianMixture mixture;
  mixture.weights = Eigen::VectorXd::Zero(components);
  Eigen::VectorXd member(n);
  for (int c = 0; c < components; ++c) {
    for (Eigen::Index t = 0; t < n; ++t) member(t) = labels[static_cast<std::size_t>(t)] == c;
    const double count = member.sum();
    mixture.weights(c) = count / static_cast<double>(n);
    // A cluster of one frame has no spread of its own; the data's covariance stands in.
    mixture.components.push_back(
        count >= 2.0 ? Gaussian::fit(frames, member, options.covariance, options.floor)
                     : Gaussian(centres.row(c).transpose(), global.covariance()));
    if (count == 0.0)
      events.push_back(fmt::format("initialisation: k-means cluster {} is empty", c));
  }
  return mixture;
}

}  // namespace

std::vector<std::string> MixtureOptions::problems() const {
  std::vector<std::string> p;
  if (components < 1) p.push_back(fmt::format("components must be at least 1, got {}", components));
  if (max_iterations < 1)
    p.push_back(fmt::format("max_iterations must be at least 1, got {}", max_iterations));
  if (!(tolerance >= 0.0)) p.push_back(fmt::format("tolerance must be ≥ 0, got {}", tolerance));
  if (!(floor.eigenvalue_floor >= 0.0) || !(floor.relative_floor >= 0.0))
    p.push_back(fmt::format("covariance floors must be ≥ 0, got {} and {}", floor.eigenvalue_floor,
                            floor.relative_floor));
  return p;
}

void MixtureOptions::validate() const { throw_problems("mixture options", problems()); }

double GaussianMixture::log_likelihood(const Eigen::Ref<const Eigen::MatrixXd>& frames) const {
  return frame_log_likelihoods(frames).sum();
}

Eigen::VectorXd GaussianMixture::frame_log_likelihoods(
    const Eigen::Ref<const Eigen::MatrixXd>& frames) const {
  return row_log_sum_exp(log_joint(*this, frames));
}

Eigen::MatrixXd GaussianMixture::log_responsibilities(
    const Eigen::Ref<const Eigen::MatrixXd>& frames) const {
  Eigen::VectorXd frame_log_p;
  return log_responsibilities_of(*this, frames, frame_log_p);
}

std::int64_t GaussianMixture::free_parameters(CovarianceType type) const {
  const std::int64_t m = size();
  const std::int64_t d = dims();
  const std::int64_t covariance = type == CovarianceType::Full ? d * (d + 1) / 2 : d;
  return (m - 1) + m * d + m * covariance;
}

double em_step(const Eigen::Ref<const Eigen::MatrixXd>& frames, GaussianMixture& mixture,
               CovarianceType covariance, const CovarianceFloor& floor, int iteration,
               std::vector<std::string>* events) {
  Eigen::VectorXd frame_log_p;
  const Eigen::MatrixXd log_r = log_responsibilities_of(mixture, frames, frame_log_p);
  const double before = frame_log_p.sum();

  const Eigen::MatrixXd responsibilities = log_r.array().exp();
  const Eigen::VectorXd counts = responsibilities.colwise().sum().transpose();
  std::vector<int> lost;
  for (int m = 0; m < mixture.size(); ++m) {
    if (counts(m) < kLostComponentFrames) {
      lost.push_back(m);
      mixture.weights(m) = 0.0;
      continue;
    }
    mixture.components[static_cast<std::size_t>(m)] =
        Gaussian::fit(frames, responsibilities.col(m), covariance, floor);
    mixture.weights(m) = counts(m);
  }
  mixture.weights /= mixture.weights.sum();
  if (!lost.empty()) reseed_lost_components(frames, mixture, lost, iteration, events);
  return before;
}

MixtureFit fit_gaussian_mixture(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                                const MixtureOptions& options) {
  options.validate();
  check_frames(frames, options.components, "Gaussian mixture");
  MixtureFit fit;
  fit.mixture = initial_mixture(frames, options, fit.events);
  while (fit.iterations < options.max_iterations) {
    const double log_l = em_step(frames, fit.mixture, options.covariance, options.floor,
                                 fit.iterations + 1, &fit.events);
    fit.log_likelihood_history.push_back(log_l);
    ++fit.iterations;
    const std::size_t h = fit.log_likelihood_history.size();
    if (h >= 2 && fit.log_likelihood_history[h - 1] - fit.log_likelihood_history[h - 2] <=
                      options.tolerance * std::max(1.0, std::abs(log_l))) {
      fit.converged = true;
      break;
    }
  }
  fit.log_likelihood_history.push_back(fit.mixture.log_likelihood(frames));
  return fit;
}

BicChoice fit_gaussian_mixture_bic(const Eigen::Ref<const Eigen::MatrixXd>& frames, int k_min,
                                   int k_max, MixtureOptions options) {
  if (k_min < 1 || k_max < k_min) {
    throw InvalidArgument(
        fmt::format("BIC component range [{}, {}] must satisfy 1 ≤ k_min ≤ k_max", k_min, k_max));
  }
  check_frames(frames, k_max, "Gaussian mixture (BIC)");
  BicChoice choice;
  double best_bic = std::numeric_limits<double>::infinity();
  const double log_n = std::log(static_cast<double>(frames.rows()));
  for (int k = k_min; k <= k_max; ++k) {
    options.components = k;
    MixtureFit fit = fit_gaussian_mixture(frames, options);
    const double bic = -2.0 * fit.log_likelihood_history.back() +
                       static_cast<double>(fit.mixture.free_parameters(options.covariance)) * log_n;
    choice.bic.emplace_back(k, bic);
    if (bic < best_bic) {
      best_bic = bic;
      choice.best = std::move(fit);
    }
  }
  return choice;
}

std::vector<int> kmeans_plus_plus_centres(const Eigen::Ref<const Eigen::MatrixXd>& frames, int k,
                                          std::mt19937_64& rng) {
  const Eigen::Index n = frames.rows();
  if (k < 1 || k > n) {
    throw InvalidArgument(fmt::format("k-means++: k = {} must be in [1, {}] (the frames)", k, n));
  }
  std::vector<int> chosen;
  chosen.push_back(static_cast<int>(uniform_index(rng, n)));
  Eigen::VectorXd nearest = (frames.rowwise() - frames.row(chosen.back())).rowwise().squaredNorm();
  while (static_cast<int>(chosen.size()) < k) {
    const double total = nearest.sum();
    Eigen::Index pick = 0;
    if (!(total > 0.0)) {
      // Every frame coincides with a chosen centre: no distance to weight by.
      pick = uniform_index(rng, n);
    } else {
      const double target = uniform01(rng) * total;
      double cumulative = 0.0;
      pick = -1;
      for (Eigen::Index t = 0; t < n; ++t) {
        if (nearest(t) <= 0.0) continue;
        cumulative += nearest(t);
        pick = t;
        if (cumulative > target) break;
      }
    }
    chosen.push_back(static_cast<int>(pick));
    nearest = nearest.cwiseMin((frames.rowwise() - frames.row(pick)).rowwise().squaredNorm());
  }
  return chosen;
}

std::vector<int> kmeans(const Eigen::Ref<const Eigen::MatrixXd>& frames, Eigen::MatrixXd& centres,
                        int max_iterations) {
  const Eigen::Index n = frames.rows();
  const Eigen::Index k = centres.rows();
  if (centres.cols() != frames.cols()) {
    throw DimensionError("k-means centre dimensions", frames.cols(), centres.cols());
  }
  std::vector<int> labels(static_cast<std::size_t>(n), -1);
  for (int round = 0; round < max_iterations; ++round) {
    bool changed = false;
    for (Eigen::Index t = 0; t < n; ++t) {
      Eigen::Index best = 0;
      (centres.rowwise() - frames.row(t)).rowwise().squaredNorm().minCoeff(&best);
      auto& label = labels[static_cast<std::size_t>(t)];
      if (label != static_cast<int>(best)) {
        label = static_cast<int>(best);
        changed = true;
      }
    }
    if (!changed) break;
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(k, frames.cols());
    Eigen::VectorXd counts = Eigen::VectorXd::Zero(k);
    for (Eigen::Index t = 0; t < n; ++t) {
      const int label = labels[static_cast<std::size_t>(t)];
      sums.row(label) += frames.row(t);
      counts(label) += 1.0;
    }
    for (Eigen::Index c = 0; c < k; ++c) {
      if (counts(c) > 0.0) centres.row(c) = sums.row(c) / counts(c);
    }
  }
  return labels;
}

}  // namespace duet
