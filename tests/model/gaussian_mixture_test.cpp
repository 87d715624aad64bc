// Gaussian mixture EM: recovery of a known 3-component mixture, monotone log-likelihood, BIC
// choosing the true number of components, reproducibility, re-seeding and degenerate data.
#include "duet/model/gaussian_mixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "duet/io/error.hpp"

namespace duet {
namespace {

struct TrueMixture {
  std::vector<double> weights{0.5, 0.3, 0.2};
  std::vector<Eigen::Vector2d> means{{0.0, 0.0}, {10.0, 0.0}, {0.0, 10.0}};
  std::vector<Eigen::Matrix2d> covariances{(Eigen::Matrix2d() << 1.0, 0.3, 0.3, 0.5).finished(),
                                           (Eigen::Matrix2d() << 0.6, 0.0, 0.0, 1.2).finished(),
                                           (Eigen::Matrix2d() << 0.8, -0.2, -0.2, 0.8).finished()};

  Eigen::MatrixXd sample(int n, std::uint64_t seed) const {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal;
    std::discrete_distribution<int> pick(weights.begin(), weights.end());
    Eigen::MatrixXd frames(n, 2);
    for (int t = 0; t < n; ++t) {
      const int m = pick(rng);
      const Eigen::Matrix2d lower = covariances[m].llt().matrixL();
      const Eigen::Vector2d z(normal(rng), normal(rng));
      frames.row(t) = (means[m] + lower * z).transpose();
    }
    return frames;
  }
};

MixtureOptions options_with(int components, std::uint64_t seed,
                            CovarianceType covariance = CovarianceType::Full) {
  MixtureOptions options;
  options.components = components;
  options.seed = seed;
  options.covariance = covariance;
  return options;
}

// Index of the fitted component whose mean is nearest `mean`.
int nearest_component(const GaussianMixture& mixture, const Eigen::Vector2d& mean) {
  int best = 0;
  for (int m = 1; m < mixture.size(); ++m) {
    if ((mixture.components[m].mean() - mean).norm() <
        (mixture.components[best].mean() - mean).norm()) {
      best = m;
    }
  }
  return best;
}

TEST(GaussianMixture, RecoversKnownParameters) {
  const TrueMixture truth;
  const int n = 6000;
  const MixtureFit fit = fit_gaussian_mixture(truth.sample(n, 7), options_with(3, 3));
  ASSERT_EQ(fit.mixture.size(), 3);
  std::vector<bool> used(3, false);
  for (int m = 0; m < 3; ++m) {
    const int j = nearest_component(fit.mixture, truth.means[m]);
    EXPECT_FALSE(used[j]) << "two true components matched fitted component " << j;
    used[j] = true;
    // Sampling error of a weight is √(w(1 − w)/N) ≤ 0.0065 at N = 6000; 0.03 is > 4.5σ.
    EXPECT_NEAR(fit.mixture.weights(j), truth.weights[m], 0.03) << "component " << m;
    // A mean's error is σ/√(w N) ≤ √1.2/√1200 ≈ 0.032 per axis; 0.15 is > 4.5σ.
    EXPECT_LT((fit.mixture.components[j].mean() - truth.means[m]).cwiseAbs().maxCoeff(), 0.15);
    // A variance's relative error is ≈ √(2/(w N)) ≤ 0.041; 0.25 absolute on entries ≤ 1.2.
    EXPECT_LT((fit.mixture.components[j].covariance() - truth.covariances[m]).cwiseAbs().maxCoeff(),
              0.25);
  }
  EXPECT_TRUE(fit.converged);
  EXPECT_NEAR(fit.mixture.weights.sum(), 1.0, 1e-12);
}

struct HistoryCase {
  CovarianceType covariance;
  int components;
  std::uint64_t seed;
};
class MixtureHistory : public ::testing::TestWithParam<HistoryCase> {};

TEST_P(MixtureHistory, LogLikelihoodNeverDecreases) {
  const auto& c = GetParam();
  const Eigen::MatrixXd frames = TrueMixture{}.sample(800, c.seed + 100);
  const MixtureFit fit =
      fit_gaussian_mixture(frames, options_with(c.components, c.seed, c.covariance));
  ASSERT_EQ(fit.log_likelihood_history.size(), static_cast<std::size_t>(fit.iterations + 1));
  for (std::size_t i = 1; i < fit.log_likelihood_history.size(); ++i) {
    // EM is monotone; 1e-9 relative allows the rounding of a sum over 800 frames.
    const double previous = fit.log_likelihood_history[i - 1];
    EXPECT_GE(fit.log_likelihood_history[i], previous - 1e-9 * std::abs(previous))
        << "iteration " << i;
  }
  EXPECT_DOUBLE_EQ(fit.log_likelihood_history.back(), fit.mixture.log_likelihood(frames));
}
INSTANTIATE_TEST_SUITE_P(Cases, MixtureHistory,
                         ::testing::Values(HistoryCase{CovarianceType::Full, 3, 1},
                                           HistoryCase{CovarianceType::Full, 8, 2},
                                           HistoryCase{CovarianceType::Diagonal, 3, 3},
                                           HistoryCase{CovarianceType::Diagonal, 12, 4},
                                           HistoryCase{CovarianceType::Full, 20, 5}));

TEST(GaussianMixture, BicPicksTheTrueNumberOfComponents) {
  const Eigen::MatrixXd frames = TrueMixture{}.sample(1500, 11);
  const BicChoice choice = fit_gaussian_mixture_bic(frames, 1, 6, options_with(1, 5));
  ASSERT_EQ(choice.bic.size(), 6u);
  EXPECT_EQ(choice.best.mixture.size(), 3);
  for (const auto& [k, bic] : choice.bic) EXPECT_TRUE(std::isfinite(bic)) << k;
}

TEST(GaussianMixture, FreeParameterCount) {
  GaussianMixture mixture;
  mixture.weights = Eigen::VectorXd::Constant(4, 0.25);
  mixture.components.assign(4, Gaussian(Eigen::VectorXd::Zero(3), Eigen::MatrixXd::Identity(3, 3)));
  // By hand: 3 weights + 4·3 means + 4·6 (full) or 4·3 (diagonal) covariance entries.
  EXPECT_EQ(mixture.free_parameters(CovarianceType::Full), 3 + 12 + 24);
  EXPECT_EQ(mixture.free_parameters(CovarianceType::Diagonal), 3 + 12 + 12);
}

TEST(GaussianMixture, SameSeedGivesIdenticalFit) {
  const Eigen::MatrixXd frames = TrueMixture{}.sample(500, 21);
  const MixtureOptions options = options_with(5, 42);
  const MixtureFit a = fit_gaussian_mixture(frames, options);
  const MixtureFit b = fit_gaussian_mixture(frames, options);
  EXPECT_EQ(a.log_likelihood_history, b.log_likelihood_history);
  EXPECT_EQ(a.mixture.weights, b.mixture.weights);
  for (int m = 0; m < a.mixture.size(); ++m) {
    EXPECT_EQ(a.mixture.components[m].mean(), b.mixture.components[m].mean());
    EXPECT_EQ(a.mixture.components[m].covariance(), b.mixture.components[m].covariance());
  }
}

// Hand computation: equal weights, unit variances at ±1; at x = 0 both responsibilities are ½
// and p(0) = N(0; 1, 1) = e^{−½}/√(2π).
TEST(GaussianMixture, ResponsibilitiesOfASymmetricCase) {
  GaussianMixture mixture;
  mixture.weights = Eigen::Vector2d(0.5, 0.5);
  mixture.components = {
      Gaussian(Eigen::VectorXd::Constant(1, -1.0), Eigen::MatrixXd::Identity(1, 1)),
      Gaussian(Eigen::VectorXd::Constant(1, 1.0), Eigen::MatrixXd::Identity(1, 1))};
  const Eigen::MatrixXd x = Eigen::MatrixXd::Zero(1, 1);
  const Eigen::MatrixXd r = mixture.log_responsibilities(x);
  EXPECT_NEAR(r(0, 0), std::log(0.5), 1e-15);
  EXPECT_NEAR(r(0, 1), std::log(0.5), 1e-15);
  EXPECT_NEAR(mixture.log_likelihood(x), -0.5 - 0.5 * std::log(2.0 * std::numbers::pi), 1e-15);
}

TEST(GaussianMixture, LostComponentIsReseededAndRaisesLikelihood) {
  const Eigen::MatrixXd frames = TrueMixture{}.sample(300, 31);
  GaussianMixture mixture;
  mixture.weights = Eigen::Vector2d(0.5, 0.5);
  // The second component sits far from every frame: its responsibilities underflow to zero.
  mixture.components = {Gaussian(Eigen::Vector2d(3.0, 3.0), 20.0 * Eigen::Matrix2d::Identity()),
                        Gaussian(Eigen::Vector2d(1e6, 1e6), Eigen::Matrix2d::Identity())};
  const double before = mixture.log_likelihood(frames);
  std::vector<std::string> events;
  EXPECT_DOUBLE_EQ(em_step(frames, mixture, CovarianceType::Full, {}, 1, &events), before);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NE(events[0].find("component 1 lost its weight; re-seeded at frame"), std::string::npos)
      << events[0];
  EXPECT_GT(mixture.weights(1), 0.0);
  EXPECT_LT(mixture.components[1].mean().norm(), 100.0);
  EXPECT_GT(mixture.log_likelihood(frames), before);
}

TEST(GaussianMixture, IdenticalFramesGiveNoNaN) {
  const Eigen::MatrixXd frames = Eigen::MatrixXd::Constant(40, 3, 7.5);
  const MixtureFit fit = fit_gaussian_mixture(frames, options_with(4, 1));
  EXPECT_TRUE(fit.mixture.weights.allFinite());
  EXPECT_NEAR(fit.mixture.weights.sum(), 1.0, 1e-12);
  for (const Gaussian& g : fit.mixture.components) {
    EXPECT_TRUE(g.mean().allFinite());
    EXPECT_TRUE(g.covariance().allFinite());
  }
  for (double l : fit.log_likelihood_history) EXPECT_TRUE(std::isfinite(l));
}

TEST(GaussianMixture, FewerFramesThanComponentsIsRefused) {
  try {
    fit_gaussian_mixture(Eigen::MatrixXd::Random(5, 2), options_with(6, 1));
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("5 frames are fewer than the 6 components"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(fit_gaussian_mixture(Eigen::MatrixXd::Random(5, 2), options_with(0, 1)),
               InvalidArgument);
}

TEST(KMeansPlusPlus, DistinctCentresOnDistinctFrames) {
  Eigen::MatrixXd frames(6, 1);
  frames << 0, 1, 2, 3, 4, 5;
  std::mt19937_64 rng(9);
  std::vector<int> centres = kmeans_plus_plus_centres(frames, 6, rng);
  std::sort(centres.begin(), centres.end());
  EXPECT_EQ(centres, (std::vector<int>{0, 1, 2, 3, 4, 5}));
}

// Two tight, distant groups: Lloyd's from any two seeds, one in each group, labels by group
// and moves each centre to its group's mean (by hand: 1 and 101).
TEST(KMeans, ConvergesToGroupMeans) {
  Eigen::MatrixXd frames(6, 1);
  frames << 0, 1, 2, 100, 101, 102;
  Eigen::MatrixXd centres(2, 1);
  centres << 0, 102;
  const std::vector<int> labels = kmeans(frames, centres);
  EXPECT_EQ(labels, (std::vector<int>{0, 0, 0, 1, 1, 1}));
  EXPECT_DOUBLE_EQ(centres(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(centres(1, 0), 101.0);
}

}  // namespace
}  // namespace duet
