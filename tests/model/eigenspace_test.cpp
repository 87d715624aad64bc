// Eigenspace (PCA) against closed-form variances, the project/reconstruct identity over random
// cases, energy-based k selection on hand-made eigenvalues, and an exact JSON round trip.
#include "duet/model/eigenspace.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "duet/io/error.hpp"

namespace duet {
namespace {

EigenspaceOptions with_energy(double energy) {
  EigenspaceOptions options;
  options.energy = energy;
  return options;
}
EigenspaceOptions with_dims(int dims) {
  EigenspaceOptions options;
  options.dims = dims;
  return options;
}

// Points evenly spaced on the ellipse c + a cos θ e1 + b sin θ e2 in 3-D. For N ≥ 3 evenly
// spaced angles Σ cos θ = Σ sin θ = Σ cos θ sin θ = 0 and Σ cos² θ = Σ sin² θ = N/2, so the
// mean is c exactly and the sample covariance (÷ (N − 1)) has eigenvalues a² N / (2(N − 1)),
// b² N / (2(N − 1)) and 0 along e1, e2 and e1 × e2.
struct Ellipse {
  Eigen::Vector3d centre{100.0, -20.0, 5.0};
  Eigen::Vector3d e1 = Eigen::Vector3d(1.0, 2.0, 2.0) / 3.0;
  Eigen::Vector3d e2 = Eigen::Vector3d(2.0, 1.0, -2.0) / 3.0;  // ⟂ e1, unit
  double a = 3.0;
  double b = 1.0;
  int n = 360;
  Eigen::MatrixXd frames() const {
    Eigen::MatrixXd x(n, 3);
    for (int i = 0; i < n; ++i) {
      const double theta = 2.0 * std::numbers::pi * i / n;
      x.row(i) = (centre + a * std::cos(theta) * e1 + b * std::sin(theta) * e2).transpose();
    }
    return x;
  }
};

TEST(Eigenspace, RecoversEllipseVariancesAndAxes) {
  const Ellipse ellipse;
  const Eigenspace space = Eigenspace::fit(ellipse.frames(), with_energy(1.0));
  const double scale = ellipse.n / (2.0 * (ellipse.n - 1));
  // Tolerance 1e-10 (relative): sums of 360 rounded trigonometric terms of size ≤ 10².
  ASSERT_EQ(space.eigenvalues().size(), 3);
  EXPECT_NEAR(space.eigenvalues()(0), ellipse.a * ellipse.a * scale, 1e-10 * 9);
  EXPECT_NEAR(space.eigenvalues()(1), ellipse.b * ellipse.b * scale, 1e-10 * 9);
  EXPECT_NEAR(space.eigenvalues()(2), 0.0, 1e-10 * 9);
  EXPECT_TRUE(space.mean().isApprox(ellipse.centre, 1e-12));
  EXPECT_NEAR(std::abs(space.basis().col(0).dot(ellipse.e1)), 1.0, 1e-10);
  EXPECT_NEAR(std::abs(space.basis().col(1).dot(ellipse.e2)), 1.0, 1e-10);
  // The whole energy is held by two axes: a² / (a² + b²) = 0.9 by the first.
  EXPECT_EQ(space.dims(), 2);
  EXPECT_NEAR(space.energy_curve()(0), 0.9, 1e-12);
  EXPECT_EQ(Eigenspace::fit(ellipse.frames(), with_energy(0.9)).dims(), 1);
  EXPECT_EQ(Eigenspace::fit(ellipse.frames(), with_energy(0.95)).dims(), 2);
  EXPECT_EQ(Eigenspace::fit(ellipse.frames(), with_dims(3)).dims(), 3);
}

TEST(Eigenspace, SignOfEachAxisIsFixed) {
  const Eigenspace space = Eigenspace::fit(Ellipse{}.frames(), with_dims(3));
  for (Eigen::Index j = 0; j < space.dims(); ++j) {
    Eigen::Index largest = 0;
    space.basis().col(j).cwiseAbs().maxCoeff(&largest);
    EXPECT_GT(space.basis()(largest, j), 0.0) << "column " << j;
  }
}

// Property over random shapes, both the covariance route (N ≥ D) and the SVD route (N < D):
// reconstruct∘project is the identity on the kept space, project∘reconstruct the identity on
// reduced vectors, and the basis is orthonormal.
TEST(Eigenspace, ProjectReconstructIdentityOnKeptSpace) {
  std::mt19937_64 rng(20260101);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 60; ++trial) {
    const int d = 2 + static_cast<int>(rng() % 12);
    const int n = 2 + static_cast<int>(rng() % 40);
    Eigen::MatrixXd frames(n, d);
    for (Eigen::Index i = 0; i < frames.size(); ++i) frames.data()[i] = 50.0 * normal(rng);
    const Eigenspace full = Eigenspace::fit(frames, with_energy(1.0));
    const int k = 1 + static_cast<int>(rng() % static_cast<unsigned>(full.dims()));
    const Eigenspace space = Eigenspace::fit(frames, with_dims(k));
    ASSERT_EQ(space.dims(), k);
    // 1e-9: products of ~10 unit-size terms with data of size ~10²; rounding is ~1e-13.
    EXPECT_TRUE(
        (space.basis().transpose() * space.basis()).isApprox(Eigen::MatrixXd::Identity(k, k), 1e-9))
        << "trial " << trial;
    Eigen::MatrixXd reduced(5, k);
    for (Eigen::Index i = 0; i < reduced.size(); ++i) reduced.data()[i] = 30.0 * normal(rng);
    const Eigen::MatrixXd in_space = space.reconstruct_frames(reduced);
    EXPECT_LT((space.project_frames(in_space) - reduced).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(
        (space.reconstruct_frames(space.project_frames(in_space)) - in_space).cwiseAbs().maxCoeff(),
        1e-9);
    // One-frame calls agree with the many-frame ones exactly (same arithmetic per frame).
    EXPECT_LT((space.project(in_space.row(0).transpose()) -
               space.project_frames(in_space).row(0).transpose())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12);
    EXPECT_LT((space.reconstruct(reduced.row(1).transpose()) - in_space.row(1).transpose())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12);
  }
}

struct EnergyCase {
  double energy;
  int expected;
};
class DimsForEnergy : public ::testing::TestWithParam<EnergyCase> {};

// Eigenvalues 5, 3, 1, 1 (sum 10): cumulative shares 0.5, 0.8, 0.9, 1.0, by hand.
TEST_P(DimsForEnergy, SmallestKReachingTheShare) {
  const Eigen::Vector4d curve(0.5, 0.8, 0.9, 1.0);
  EXPECT_EQ(dims_for_energy(curve, GetParam().energy), GetParam().expected);
  const Eigenspace space(Eigen::VectorXd::Zero(4), Eigen::MatrixXd::Identity(4, 1),
                         Eigen::Vector4d(5, 3, 1, 1));
  EXPECT_EQ(dims_for_energy(space.energy_curve(), GetParam().energy), GetParam().expected);
}
INSTANTIATE_TEST_SUITE_P(HandMade, DimsForEnergy,
                         ::testing::Values(EnergyCase{0.1, 1}, EnergyCase{0.5, 1},
                                           EnergyCase{0.51, 2}, EnergyCase{0.8, 2},
                                           EnergyCase{0.85, 3}, EnergyCase{0.9, 3},
                                           EnergyCase{0.95, 4}, EnergyCase{1.0, 4}));

TEST(Eigenspace, EnergyOutsideRangeIsRejected) {
  EXPECT_THROW(dims_for_energy(Eigen::Vector2d(0.5, 1.0), 0.0), InvalidArgument);
  EXPECT_THROW(Eigenspace::fit(Ellipse{}.frames(), with_energy(1.5)), InvalidArgument);
  EXPECT_THROW(Eigenspace::fit(Ellipse{}.frames(), with_dims(4)), InvalidArgument);
}

TEST(Eigenspace, JsonRoundTripIsExact) {
  const Eigenspace space = Eigenspace::fit(Ellipse{}.frames(), with_dims(2));
  const nlohmann::json parsed = nlohmann::json::parse(space.to_json().dump());
  const Eigenspace back = Eigenspace::from_json(parsed);
  EXPECT_EQ(back.mean(), space.mean());
  EXPECT_EQ(back.basis(), space.basis());
  EXPECT_EQ(back.eigenvalues(), space.eigenvalues());
}

TEST(Eigenspace, MalformedJsonNamesTheKey) {
  nlohmann::json j = Eigenspace::fit(Ellipse{}.frames()).to_json();
  j.erase("basis");
  try {
    Eigenspace::from_json(j, "m.duet");
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("basis"), std::string::npos) << e.what();
    EXPECT_EQ(e.path(), "m.duet");
  }
}

TEST(Eigenspace, DegenerateDataGivesClearErrors) {
  const auto message_of = [](const Eigen::MatrixXd& frames) {
    try {
      Eigenspace::fit(frames);
    } catch (const NumericalError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message_of(Eigen::MatrixXd::Constant(1, 3, 2.0)).find("at least 2 frames"),
            std::string::npos);
  EXPECT_NE(message_of(Eigen::MatrixXd::Constant(10, 3, 0.1)).find("identical"), std::string::npos);
  Eigen::MatrixXd with_nan = Ellipse{}.frames();
  with_nan(7, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message_of(with_nan).find("frame 7 dimension 2"), std::string::npos);
}

TEST(Eigenspace, ConstantDimensionIsKeptLast) {
  Eigen::MatrixXd frames(360, 4);
  frames.leftCols(3) = Ellipse{}.frames();
  frames.col(3).setConstant(42.0);
  const Eigenspace space = Eigenspace::fit(frames, with_energy(1.0));
  EXPECT_EQ(space.dims(), 2);
  EXPECT_EQ(space.eigenvalues().size(), 4);
  EXPECT_NEAR(space.eigenvalues()(3), 0.0, 1e-9);
  EXPECT_NEAR(space.basis()(3, 0), 0.0, 1e-12);
}

// Both options wrong: both named, and fit refuses them before looking at the frames.
TEST(Eigenspace, OptionsListEveryProblem) {
  EXPECT_TRUE(EigenspaceOptions{}.problems().empty());
  EigenspaceOptions options;
  options.energy = 0.0;
  options.dims = 0;
  const std::vector<std::string> p = options.problems();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], "energy share must be in (0, 1], got 0");
  EXPECT_EQ(p[1], "dims must be at least 1, got 0");
  try {
    Eigenspace::fit(Eigen::MatrixXd::Zero(1, 2), options);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "eigenspace options: " + p[0] + "; " + p[1]);
  }
}

}  // namespace
}  // namespace duet
