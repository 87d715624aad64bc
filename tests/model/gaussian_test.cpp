// Gaussian log-density, weighted fit and covariance floor against values worked by hand.
#include "duet/model/gaussian.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>

#include "duet/io/error.hpp"

namespace duet {
namespace {

// Σ = diag(2, ½) has |Σ| = 1; x − μ = (2, 1) gives (x − μ)ᵀ Σ⁻¹ (x − μ) = 4/2 + 1/½ = 4, so
// log N = −log 2π − ½ log 1 − 2.
TEST(Gaussian, LogDensityByHand) {
  const Gaussian g(Eigen::Vector2d(1.0, -1.0),
                   Eigen::MatrixXd(Eigen::Vector2d(2.0, 0.5).asDiagonal()));
  const double expected = -std::log(2.0 * std::numbers::pi) - 2.0;
  EXPECT_NEAR(g.log_density(Eigen::Vector2d(3.0, 0.0)), expected, 1e-14);
  EXPECT_NEAR(g.mahalanobis_squared(Eigen::Vector2d(3.0, 0.0)), 4.0, 1e-14);
  EXPECT_NEAR(g.log_determinant(), 0.0, 1e-15);
  Eigen::MatrixXd frames(2, 2);
  frames << 3.0, 0.0, 1.0, -1.0;
  Eigen::VectorXd out(2);
  g.log_density(frames, out);
  EXPECT_NEAR(out(0), expected, 1e-14);
  EXPECT_NEAR(out(1), -std::log(2.0 * std::numbers::pi), 1e-14);
}

// Points 0 and 2 with weights 1 and 3: mean 1.5, variance (1·1.5² + 3·0.5²)/4 = 0.75.
TEST(Gaussian, WeightedFitByHand) {
  Eigen::MatrixXd frames(2, 1);
  frames << 0.0, 2.0;
  for (CovarianceType type : {CovarianceType::Full, CovarianceType::Diagonal}) {
    const Gaussian g = Gaussian::fit(frames, Eigen::Vector2d(1.0, 3.0), type, {});
    EXPECT_NEAR(g.mean()(0), 1.5, 1e-15);
    EXPECT_NEAR(g.covariance()(0, 0), 0.75, 1e-15);
  }
  EXPECT_THROW(Gaussian::fit(frames, Eigen::Vector2d::Zero(), CovarianceType::Full, {}),
               NumericalError);
}

TEST(Gaussian, FloorRaisesSmallEigenvaluesOnly) {
  const Eigen::Matrix2d singular = (Eigen::Matrix2d() << 4.0, 4.0, 4.0, 4.0).finished();
  const Eigen::MatrixXd floored =
      regularised_covariance(singular, CovarianceType::Full, CovarianceFloor{1e-3, 1e-9});
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(floored);
  // Eigenvalues of the singular matrix are 0 and 8 (by hand); the 0 rises to the floor.
  EXPECT_NEAR(solver.eigenvalues()(0), 1e-3, 1e-12);
  EXPECT_NEAR(solver.eigenvalues()(1), 8.0, 1e-12);
  const Eigen::MatrixXd diagonal =
      regularised_covariance(Eigen::MatrixXd(Eigen::Vector2d(5.0, 0.0).asDiagonal()),
                             CovarianceType::Diagonal, CovarianceFloor{0.0, 0.01});
  EXPECT_DOUBLE_EQ(diagonal(1, 1), 0.05);  // 1 % of the largest
  EXPECT_THROW(Gaussian(Eigen::Vector2d::Zero(), singular), NumericalError);
}

}  // namespace
}  // namespace duet
