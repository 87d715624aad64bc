#include "duet/track/annealed_particle_filter.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "duet/core/parallel.hpp"
#include "duet/io/error.hpp"

namespace duet {

void ParticleModel::predict(Particle& /*particle*/, std::mt19937_64& /*rng*/) const {}

void ParticleModel::diffuse(Particle& particle, const Eigen::VectorXd& sigma,
                            std::mt19937_64& rng) const {
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Eigen::Index i = 0; i < particle.x.size(); ++i) particle.x[i] += sigma[i] * normal(rng);
}

Particle ParticleModel::estimate(const std::vector<Particle>& particles,
                                 const Eigen::VectorXd& weights) const {
  Particle result;
  result.x = Eigen::VectorXd::Zero(particles.front().x.size());
  Eigen::Index heaviest = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    result.x += weights[static_cast<Eigen::Index>(i)] * particles[i].x;
  }
  weights.maxCoeff(&heaviest);
  result.label = particles[static_cast<std::size_t>(heaviest)].label;
  return result;
}

std::vector<std::string> AnnealingOptions::problems() const {
  std::vector<std::string> out;
  if (layers < 1 || layers > kMaxLayers)
    out.push_back(fmt::format("layers must be in 1..{}, got {}", kMaxLayers, layers));
  if (particles < kMinParticles || particles > kMaxParticles)
    out.push_back(fmt::format("particles must be in {}..{}, got {}", kMinParticles, kMaxParticles,
                              particles));
  if (!(survival_rate > 0.0 && survival_rate < 1.0))
    out.push_back(fmt::format("survival rate must be in (0, 1), got {}", survival_rate));
  if (!(sigma_decay > 0.0 && sigma_decay <= 1.0))
    out.push_back(fmt::format("sigma decay must be in (0, 1], got {}", sigma_decay));
  if (threads < 0) out.push_back(fmt::format("threads must be ≥ 0, got {}", threads));
  return out;
}

void AnnealingOptions::validate() const { throw_problems("annealed particle filter", problems()); }

namespace {

// Normalised weights exp(−β (E − E_min)), and their survival rate 1 / (N Σ π²).
double weights_for_beta(const Eigen::VectorXd& energies, double beta, double e_min,
                        Eigen::VectorXd& weights) {
  for (Eigen::Index i = 0; i < energies.size(); ++i) {
    weights[i] = std::isfinite(energies[i]) ? std::exp(-beta * (energies[i] - e_min)) : 0.0;
  }
  weights /= weights.sum();
  return 1.0 / (static_cast<double>(energies.size()) * weights.squaredNorm());
}

}  // namespace

double choose_beta(const Eigen::VectorXd& energies, double target, Eigen::VectorXd& weights,
                   double* achieved_rate) {
  weights.resize(energies.size());
  double e_min = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < energies.size(); ++i) e_min = std::min(e_min, energies[i]);
  if (!std::isfinite(e_min)) {
    // Every particle impossible: keep them all equally (the frame carries no information).
    weights.setConstant(1.0 / static_cast<double>(energies.size()));
    if (achieved_rate != nullptr) *achieved_rate = 1.0;
    return 0.0;
  }
  // Survival falls monotonically from 1 (β = 0) as β grows; bisection in log β.
  double lo = 0.0;
  double hi = 1.0;
  while (weights_for_beta(energies, hi, e_min, weights) > target && hi < 1e12) hi *= 4.0;
  for (int iteration = 0; iteration < 60; ++iteration) {
    const double mid = 0.5 * (lo + hi);
    if (weights_for_beta(energies, mid, e_min, weights) > target) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double rate = weights_for_beta(energies, hi, e_min, weights);
  if (achieved_rate != nullptr) *achieved_rate = rate;
  return hi;
}

AnnealedParticleFilter::AnnealedParticleFilter(AnnealingOptions options)
    : options_(options), rng_(options.seed) {
  options_.validate();
}

void AnnealedParticleFilter::initialise(const Particle& start, const Eigen::VectorXd& spread) {
  if (spread.size() != start.x.size()) {
    throw DimensionError("particle filter initial spread", start.x.size(), spread.size());
  }
  std::normal_distribution<double> normal(0.0, 1.0);
  particles_.assign(static_cast<std::size_t>(options_.particles), start);
  for (auto& particle : particles_) {
    for (Eigen::Index i = 0; i < particle.x.size(); ++i) particle.x[i] += spread[i] * normal(rng_);
  }
}

void AnnealedParticleFilter::evaluate(const ParticleModel& model, Eigen::VectorXd& energies) const {
  energies.resize(static_cast<Eigen::Index>(particles_.size()));
  // Each energy lands in its own slot, so the thread count cannot change the result.
  parallel_for(particles_.size(), resolve_thread_count(options_.threads),
               [&](std::size_t i, int /*worker*/) {
                 const double e = model.energy(particles_[i]);
                 energies[static_cast<Eigen::Index>(i)] =
                     std::isnan(e) ? std::numeric_limits<double>::infinity() : e;
               });
}

void AnnealedParticleFilter::resample(const Eigen::VectorXd& weights) {
  // Systematic resampling: one uniform draw, N evenly spaced pointers into the cumulative sum.
  const std::size_t n = particles_.size();
  std::uniform_real_distribution<double> uniform(0.0, 1.0 / static_cast<double>(n));
  const double start = uniform(rng_);
  std::vector<Particle> next;
  next.reserve(n);
  double cumulative = weights[0];
  std::size_t source = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double pointer = start + static_cast<double>(k) / static_cast<double>(n);
    while (pointer > cumulative && source + 1 < n) {
      ++source;
      cumulative += weights[static_cast<Eigen::Index>(source)];
    }
    next.push_back(particles_[source]);
  }
  particles_ = std::move(next);
}

Particle AnnealedParticleFilter::step(const ParticleModel& model, const Eigen::VectorXd& base_sigma,
                                      AnnealingReport* report) {
  if (particles_.empty()) {
    throw InvalidArgument("annealed particle filter: step() before initialise()");
  }
  if (base_sigma.size() != particles_.front().x.size()) {
    throw DimensionError("particle filter diffusion sigma", particles_.front().x.size(),
                         base_sigma.size());
  }
  for (auto& particle : particles_) model.predict(particle, rng_);

  AnnealingReport local;
  Eigen::VectorXd energies;
  Eigen::VectorXd weights;
  Particle estimate;
  for (int layer = options_.layers - 1; layer >= 0; --layer) {
    // Diffusion shrinks layer by layer: full width at the first layer (m = M−1).
    const double scale = std::pow(options_.sigma_decay, options_.layers - 1 - layer);
    for (auto& particle : particles_) model.diffuse(particle, scale * base_sigma, rng_);
    evaluate(model, energies);
    local.evaluations += energies.size();
    double rate = 1.0;
    const double beta = choose_beta(energies, options_.survival_rate, weights, &rate);
    local.betas.push_back(beta);
    local.survival_rates.push_back(rate);
    if (layer == 0) {
      estimate = model.estimate(particles_, weights);
      local.best_energy = energies.minCoeff();
    }
    resample(weights);
  }
  if (report != nullptr) *report = std::move(local);
  return estimate;
}

}  // namespace duet
