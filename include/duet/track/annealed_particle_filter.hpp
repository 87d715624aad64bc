// The annealed particle filter (thesis §5.2; Deutscher, Blake & Reid 2000), written
// against an abstract particle model so the same annealing serves the body tracker and the toy
// likelihoods of the tests. The body-specific model (state layout, HMM prior, image energy)
// lives in body_tracker.hpp.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace duet {

/// One hypothesis: a continuous state vector and an optional discrete label (the HMM state the
/// particle is in; −1 when the model has none).
struct Particle {
  Eigen::VectorXd x;
  int label = -1;
};

/// What the filter needs from a model. energy() must be thread-safe (it is called concurrently
/// on different particles); every random draw goes through the generator passed in, which the
/// filter owns, so one seed fixes the whole run.
class ParticleModel {
 public:
  virtual ~ParticleModel() = default;

  /// E(X) ≥ 0 with weight w(Z, X) = exp(−E); +∞ for an impossible particle.
  virtual double energy(const Particle& particle) const = 0;

  /// Moves a particle from the previous frame's estimate to this frame (the motion prior):
  /// for the body, a successor HMM state drawn from the transition row and the coefficients
  /// pulled towards its Gaussian. Default: no change.
  virtual void predict(Particle& particle, std::mt19937_64& rng) const;

  /// Adds the layer's diffusion noise: x += N(0, diag(sigma²)). Override to keep states valid
  /// (wrap angles, clamp heights).
  virtual void diffuse(Particle& particle, const Eigen::VectorXd& sigma,
                       std::mt19937_64& rng) const;

  /// The estimate from weighted particles (weights sum to 1); default the weighted mean of x
  /// (eq. 5.2.5) and the label of the heaviest particle. Override for circular quantities.
  virtual Particle estimate(const std::vector<Particle>& particles,
                            const Eigen::VectorXd& weights) const;
};

/// Settings. Layer m = M−1 … 0 uses weights w^β_m with β_m chosen by bisection so that the
/// particle survival rate α = 1 / (N Σ π_i²) (π the normalised weights) is `survival_rate`;
/// diffusion sigma at layer m is base_sigma · sigma_decay^(M−1−m), so noise shrinks as the
/// annealing proceeds towards layer 0.
struct AnnealingOptions {
  /// The bounds validate() checks; the command line reports the same ones under its flag names.
  static constexpr int kMaxLayers = 1000;
  static constexpr int kMinParticles = 2;
  static constexpr int kMaxParticles = 1000000;
  int layers = 10;      ///< M (thesis: 10)
  int particles = 256;  ///< N per layer (thesis: 256)
  double survival_rate = 0.5;
  double sigma_decay = 0.8;
  int threads = 1;  ///< energy evaluations spread over threads; results do not change
  std::uint64_t seed = 1;
  /// Every problem ("layers must be in 1..1000, got 0").
  std::vector<std::string> problems() const;
  void validate() const;  ///< throws InvalidArgument listing every problem
};

/// Diagnostics of one frame.
struct AnnealingReport {
  std::vector<double> betas;           ///< β per layer, in the order run (layer M−1 first)
  std::vector<double> survival_rates;  ///< achieved α per layer
  long evaluations = 0;                ///< energy() calls
  double best_energy = 0.0;
};

/// The filter's state between frames and the per-frame annealing run.
class AnnealedParticleFilter {
 public:
  explicit AnnealedParticleFilter(AnnealingOptions options);

  /// Starts from particles drawn around `start`: x ~ N(start.x, diag(spread²)), label kept.
  void initialise(const Particle& start, const Eigen::VectorXd& spread);

  /// Runs the M layers on the current frame (the model holds the frame's images) and returns
  /// the estimate at layer 0. `base_sigma` is the diffusion at the first (widest) layer. The
  /// particle set left behind is layer 0's, resampled, ready for the next frame's predict()
  /// (eq. 5.2.6).
  Particle step(const ParticleModel& model, const Eigen::VectorXd& base_sigma,
                AnnealingReport* report = nullptr);

  const std::vector<Particle>& particles() const { return particles_; }
  const AnnealingOptions& options() const { return options_; }

 private:
  void evaluate(const ParticleModel& model, Eigen::VectorXd& energies) const;
  void resample(const Eigen::VectorXd& weights);

  AnnealingOptions options_;
  std::mt19937_64 rng_;
  std::vector<Particle> particles_;
};

/// β such that the survival rate of exp(−β E) is `target` (bisection on [0, β_max]); the
/// weights it gives, normalised, are written to `weights`. Exposed for tests.
double choose_beta(const Eigen::VectorXd& energies, double target, Eigen::VectorXd& weights,
                   double* achieved_rate = nullptr);

}  // namespace duet
