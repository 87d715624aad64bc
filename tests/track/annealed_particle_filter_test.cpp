// The annealed particle filter on toy likelihoods whose optimum is known in closed form.
#include "duet/track/annealed_particle_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "duet/io/error.hpp"

namespace duet {
namespace {

// E(x) = ½ (x − c)ᵀ diag(1/s²) (x − c): a Gaussian likelihood with its optimum at c.
class QuadraticBowl : public ParticleModel {
 public:
  QuadraticBowl(Eigen::VectorXd centre, Eigen::VectorXd scale)
      : centre_(std::move(centre)), scale_(std::move(scale)) {}
  double energy(const Particle& p) const override {
    return 0.5 * ((p.x - centre_).array() / scale_.array()).square().sum();
  }

 private:
  Eigen::VectorXd centre_;
  Eigen::VectorXd scale_;
};

// Two wells: a shallow one near the start and the deep one (the optimum) farther away, the
// multi-modal case annealing is for.
class TwoWells : public ParticleModel {
 public:
  double energy(const Particle& p) const override {
    const double shallow = 2.0 + 0.5 * (p.x.array() - 0.5).square().sum() / 0.01;
    const double deep = 0.5 * (p.x.array() - 3.0).square().sum() / 0.01;
    return std::min(shallow, deep);
  }
};

TEST(ChooseBeta, AchievesTheTargetSurvivalRate) {
  std::mt19937_64 rng(7);
  std::exponential_distribution<double> exponential(0.2);
  Eigen::VectorXd energies(500);
  for (auto& e : energies) e = exponential(rng);
  Eigen::VectorXd weights;
  double rate = 0.0;
  const double beta = choose_beta(energies, 0.5, weights, &rate);
  EXPECT_GT(beta, 0.0);
  // Bisection to 60 halvings: the rate is within 1e-6 of the target.
  EXPECT_NEAR(rate, 0.5, 1e-6);
  EXPECT_NEAR(weights.sum(), 1.0, 1e-12);
  // Independent check of the definition α = 1 / (N Σ π²).
  Eigen::VectorXd w = (-beta * (energies.array() - energies.minCoeff())).exp();
  w /= w.sum();
  EXPECT_NEAR(1.0 / (500.0 * w.squaredNorm()), rate, 1e-9);
}

TEST(ChooseBeta, AllImpossibleParticlesKeepUniformWeights) {
  Eigen::VectorXd energies = Eigen::VectorXd::Constant(10, std::numeric_limits<double>::infinity());
  Eigen::VectorXd weights;
  choose_beta(energies, 0.5, weights);
  EXPECT_TRUE(weights.isApproxToConstant(0.1));
}

TEST(AnnealedParticleFilter, ConvergesToTheOptimumOfAQuadraticBowl) {
  const Eigen::Vector2d centre(1.5, -0.7);
  QuadraticBowl bowl(centre, Eigen::Vector2d(0.05, 0.05));
  AnnealingOptions options;
  options.layers = 10;
  options.particles = 256;
  options.seed = 3;
  AnnealedParticleFilter filter(options);
  Particle start{Eigen::Vector2d(0.0, 0.0), -1};
  filter.initialise(start, Eigen::Vector2d(1.0, 1.0));
  AnnealingReport report;
  const Particle estimate = filter.step(bowl, Eigen::Vector2d(0.5, 0.5), &report);
  // The posterior's own spread is 0.05 in each axis; the estimate should land well inside it.
  EXPECT_LT((estimate.x - centre).norm(), 0.05);
  EXPECT_EQ(report.betas.size(), 10u);
  EXPECT_EQ(report.evaluations, 10 * 256);
  for (double rate : report.survival_rates) EXPECT_NEAR(rate, 0.5, 1e-6);
  // β grows as annealing sharpens the weighting.
  EXPECT_GT(report.betas.back(), report.betas.front());
}

TEST(AnnealedParticleFilter, FindsTheDeepWellNotTheNearShallowOne) {
  TwoWells wells;
  AnnealingOptions options;
  options.seed = 11;
  AnnealedParticleFilter filter(options);
  filter.initialise(Particle{Eigen::Vector2d(0.5, 0.5), -1}, Eigen::Vector2d(2.0, 2.0));
  // A static scene over three frames: the first frame finds the deep well, the next two settle
  // in it (the fixed survival rate keeps some weight on the shallow well within one frame).
  Particle estimate;
  for (int frame = 0; frame < 3; ++frame) estimate = filter.step(wells, Eigen::Vector2d(1.0, 1.0));
  EXPECT_LT((estimate.x - Eigen::Vector2d(3.0, 3.0)).norm(), 0.1);
}

TEST(AnnealedParticleFilter, ResultsDoNotDependOnTheThreadCount) {
  QuadraticBowl bowl(Eigen::Vector3d(0.3, 0.2, -0.4), Eigen::Vector3d(0.1, 0.2, 0.3));
  auto run = [&](int threads) {
    AnnealingOptions options;
    options.threads = threads;
    options.seed = 5;
    AnnealedParticleFilter filter(options);
    filter.initialise(Particle{Eigen::Vector3d::Zero(), -1}, Eigen::Vector3d::Ones());
    Eigen::MatrixXd estimates(3, 3);
    for (int frame = 0; frame < 3; ++frame) {
      estimates.col(frame) = filter.step(bowl, Eigen::Vector3d::Constant(0.3)).x;
    }
    return estimates;
  };
  const Eigen::MatrixXd one = run(1);
  const Eigen::MatrixXd two = run(2);
  EXPECT_EQ((one - two).cwiseAbs().maxCoeff(), 0.0);  // bit-identical
}

TEST(AnnealingOptions, BadSettingsAreListedTogether) {
  AnnealingOptions options;
  options.layers = 0;
  options.particles = 1;
  options.survival_rate = 1.5;
  try {
    options.validate();
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("layers"), std::string::npos);
    EXPECT_NE(message.find("particles"), std::string::npos);
    EXPECT_NE(message.find("survival"), std::string::npos);
  }
}

}  // namespace
}  // namespace duet
