// GaussianEmission against closed-form values (tests/reference/hmm_reference.py, 2×2 inverse)
// and weighted-fit formulas.
#include "duet/model/emission.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "duet/io/error.hpp"

namespace duet {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

GaussianEmission two_states() {
  VectorXd mu0(2), mu1(2);
  mu0 << 1.0, -2.0;
  mu1 << 0.0, 0.0;
  MatrixXd s0(2, 2);
  s0 << 2.0, 0.6, 0.6, 1.0;
  return GaussianEmission({Gaussian(mu0, s0), Gaussian(mu1, MatrixXd::Identity(2, 2))},
                          CovarianceType::Full);
}

TEST(GaussianEmission, LogLikelihoodsMatchClosedForm) {
  MatrixXd frames(3, 2);
  frames << 1.0, -2.0, 0.5, 0.3, -3.0, 4.0;
  const MatrixXd ll = two_states().log_likelihoods(frames);
  ASSERT_EQ(ll.rows(), 3);
  ASSERT_EQ(ll.cols(), 2);
  // State 0: values printed by hmm_reference.py ("gaussian2d"); 1e-12 = rounding of a 2×2 solve.
  EXPECT_NEAR(ll(0, 0), -2.0852251873273988, 1e-12);
  EXPECT_NEAR(ll(1, 0), -5.8077861629371537, 1e-12);
  EXPECT_NEAR(ll(2, 0), -37.694981284888371, 1e-12);
  // State 1 is N(0, I): −log 2π − ½|x|².
  for (int t = 0; t < 3; ++t) {
    EXPECT_NEAR(ll(t, 1), -std::log(2.0 * M_PI) - 0.5 * frames.row(t).squaredNorm(), 1e-12);
  }
}

TEST(GaussianEmission, WrongWidthIsDimensionError) {
  EXPECT_THROW(two_states().log_likelihoods(MatrixXd::Zero(4, 3)), DimensionError);
}

TEST(GaussianEmission, RefitIsWeightedMeanAndCovarianceAndReportsLostStates) {
  // Frames 0–2 belong to state 0 with weights 1, 1, 2; state 1 gets total weight 0.5 < 1.
  MatrixXd frames(4, 2);
  frames << 0.0, 0.0, 2.0, 0.0, 1.0, 3.0, 9.0, 9.0;
  MatrixXd gamma(4, 2);
  gamma << 1.0, 0.0, 1.0, 0.0, 2.0, 0.0, 0.0, 0.5;
  GaussianEmission e = two_states();
  const Gaussian before = e.state(1);
  EmissionRefitOptions options;
  options.floor.eigenvalue_floor = 1e-9;
  const std::vector<Eigen::Index> lost = e.refit(frames, gamma, options);
  ASSERT_EQ(lost, std::vector<Eigen::Index>{1});
  // Mean = (0 + 2 + 2·1, 0 + 0 + 2·3) / 4 = (1, 1.5).
  EXPECT_NEAR(e.state(0).mean()(0), 1.0, 1e-14);
  EXPECT_NEAR(e.state(0).mean()(1), 1.5, 1e-14);
  // Σ = Σ w (x−μ)(x−μ)ᵀ / 4: deviations (−1,−1.5), (1,−1.5), (0,1.5)×2
  //   xx = (1 + 1 + 0)/4 = 0.5; xy = (1.5 − 1.5 + 0)/4 = 0; yy = (2.25·2 + 2.25·2)/4 = 2.25.
  EXPECT_NEAR(e.state(0).covariance()(0, 0), 0.5, 1e-14);
  EXPECT_NEAR(e.state(0).covariance()(0, 1), 0.0, 1e-14);
  EXPECT_NEAR(e.state(0).covariance()(1, 1), 2.25, 1e-14);
  EXPECT_EQ(e.state(1).mean(), before.mean());  // a lost state is left for the trainer
}

TEST(GaussianEmission, SampleMomentsMatchState) {
  const GaussianEmission e = two_states();
  std::mt19937_64 rng(3);
  const int draws = 40000;
  MatrixXd x(draws, 2);
  for (int k = 0; k < draws; ++k) x.row(k) = e.sample(0, rng).transpose();
  const VectorXd mean = x.colwise().mean();
  const MatrixXd centred = x.rowwise() - mean.transpose();
  const MatrixXd cov = centred.transpose() * centred / draws;
  // Standard error of a mean ≈ σ/√N ≤ √2/200 ≈ 0.007; of a covariance ≈ 2/200 = 0.01: 0.04 ≈ 4σ.
  EXPECT_NEAR(mean(0), 1.0, 0.04);
  EXPECT_NEAR(mean(1), -2.0, 0.04);
  EXPECT_NEAR(cov(0, 0), 2.0, 0.06);
  EXPECT_NEAR(cov(0, 1), 0.6, 0.04);
  EXPECT_NEAR(cov(1, 1), 1.0, 0.04);
}

TEST(GaussianEmission, RejectsMixedDimensions) {
  EXPECT_THROW(GaussianEmission({Gaussian(VectorXd::Zero(2), MatrixXd::Identity(2, 2)),
                                 Gaussian(VectorXd::Zero(3), MatrixXd::Identity(3, 3))},
                                CovarianceType::Full),
               InvalidArgument);
  EXPECT_THROW(GaussianEmission({}, CovarianceType::Full), InvalidArgument);
}

}  // namespace
}  // namespace duet
