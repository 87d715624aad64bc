// The model pictures against values worked out by hand: covariance ellipses of an axis-aligned
// and a 45°-rotated covariance, the transitions above a threshold of a hand-made matrix, and the
// pictures of a tiny hand-built 2-state HMM in a known eigenspace (ellipse means, energy curve,
// point subsampling, the Viterbi state of frames that sit on a state's mean).
#include "duet/model/model_pictures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

#include "duet/io/error.hpp"

namespace duet {
namespace {

using Eigen::Matrix2d;
using Eigen::MatrixXd;
using Eigen::Vector2d;
using Eigen::VectorXd;

// Rounding of a few double operations (cos, sin, sqrt, a 2 × 2 eigen-solve) on values of order
// 1–100.
constexpr double kTight = 1e-9;

void expect_point(const Vector2d& got, double x, double y, const char* what) {
  EXPECT_NEAR(got.x(), x, kTight) << what;
  EXPECT_NEAR(got.y(), y, kTight) << what;
}

TEST(CovarianceEllipse, AxisAlignedTwoSigmaStartsAtTheMajorAxisAndTurnsCounterClockwise) {
  // diag(4, 1): semi-axes √4 = 2 along x and √1 = 1 along y; at 2σ, 4 and 2.
  const Vector2d mean(1.0, -2.0);
  const auto outline = covariance_ellipse(mean, Eigen::Vector2d(4.0, 1.0).asDiagonal(), 2.0, 4);
  ASSERT_EQ(outline.size(), 4u);
  expect_point(outline[0], 1.0 + 4.0, -2.0, "θ = 0");
  expect_point(outline[1], 1.0, -2.0 + 2.0, "θ = π/2");
  expect_point(outline[2], 1.0 - 4.0, -2.0, "θ = π");
  expect_point(outline[3], 1.0, -2.0 - 2.0, "θ = 3π/2");
}

TEST(CovarianceEllipse, RotatedCovarianceHasItsSemiAxesAlongItsEigenvectors) {
  // R(45°) diag(9, 1) Rᵀ = [5 4; 4 5]: eigenvalue 9 along (1, 1)/√2, 1 along (−1, 1)/√2, so the
  // 1σ semi-axes are 3 and 1.
  Matrix2d covariance;
  covariance << 5, 4, 4, 5;
  const Vector2d mean(10.0, 20.0);
  const double h = 1.0 / std::sqrt(2.0);
  const auto four = covariance_ellipse(mean, covariance, 1.0, 4);
  ASSERT_EQ(four.size(), 4u);
  expect_point(four[0], 10.0 + 3 * h, 20.0 + 3 * h, "major end");
  expect_point(four[1], 10.0 - h, 20.0 + h, "minor end");
  expect_point(four[2], 10.0 - 3 * h, 20.0 - 3 * h, "other major end");
  expect_point(four[3], 10.0 + h, 20.0 - h, "other minor end");

  // Every point of a finer outline is at Mahalanobis distance 1: Σ⁻¹ = [5 −4; −4 5] / 9.
  const auto outline = covariance_ellipse(mean, covariance, 1.0, 64);
  ASSERT_EQ(outline.size(), 64u);
  double farthest = 0.0, nearest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < outline.size(); ++i) {
    const double dx = outline[i].x() - 10.0, dy = outline[i].y() - 20.0;
    EXPECT_NEAR((5 * dx * dx - 8 * dx * dy + 5 * dy * dy) / 9.0, 1.0, kTight) << i;
    farthest = std::max(farthest, std::hypot(dx, dy));
    nearest = std::min(nearest, std::hypot(dx, dy));
  }
  EXPECT_NEAR(farthest, 3.0, kTight);
  EXPECT_NEAR(nearest, 1.0, kTight);
}

TEST(CovarianceEllipse, SingularCovarianceIsASegmentAlongItsOneDirection) {
  // [1 1; 1 1]: eigenvalues 2 along (1, 1)/√2 and 0 — the "ellipse" is a segment of half-length √2.
  Matrix2d covariance;
  covariance << 1, 1, 1, 1;
  const auto outline = covariance_ellipse(Vector2d::Zero(), covariance, 1.0, 4);
  expect_point(outline[0], 1.0, 1.0, "θ = 0");
  expect_point(outline[1], 0.0, 0.0, "θ = π/2");
  expect_point(outline[2], -1.0, -1.0, "θ = π");
}

TEST(CovarianceEllipse, NonSymmetricOrIndefiniteCovarianceIsANumericalError) {
  Matrix2d non_symmetric;
  non_symmetric << 2, 1, 0, 2;
  EXPECT_THROW(covariance_ellipse(Vector2d::Zero(), non_symmetric, 1.0, 8), NumericalError);
  Matrix2d indefinite;
  indefinite << 1, 2, 2, 1;  // eigenvalues 3 and −1
  EXPECT_THROW(covariance_ellipse(Vector2d::Zero(), indefinite, 1.0, 8), NumericalError);
  Matrix2d not_finite = Matrix2d::Identity();
  not_finite(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(covariance_ellipse(Vector2d::Zero(), not_finite, 1.0, 8), NumericalError);
}

TEST(CovarianceEllipse, TooFewPointsOrANonPositiveSigmaIsAnInvalidArgument) {
  const Matrix2d identity = Matrix2d::Identity();
  EXPECT_THROW(covariance_ellipse(Vector2d::Zero(), identity, 1.0, 2), InvalidArgument);
  EXPECT_THROW(covariance_ellipse(Vector2d::Zero(), identity, 0.0, 8), InvalidArgument);
  EXPECT_THROW(covariance_ellipse(Vector2d::Zero(), identity, -1.0, 8), InvalidArgument);
  EXPECT_THROW(
      covariance_ellipse(Vector2d::Zero(), identity, std::numeric_limits<double>::quiet_NaN(), 8),
      InvalidArgument);
  EXPECT_EQ(covariance_ellipse(Vector2d::Zero(), identity, 1.0, 3).size(), 3u);
}

TEST(TransitionsAbove, OffDiagonalEntriesStrictlyAboveTheThresholdInRowMajorOrder) {
  MatrixXd a(3, 3);
  a << 0.5, 0.3, 0.2,    //
      0.01, 0.98, 0.01,  // exactly the threshold: not above it
      0.0, 0.6, 0.4;
  const auto above = transitions_above(a, 0.01);
  ASSERT_EQ(above.size(), 3u);
  const std::vector<std::tuple<Eigen::Index, Eigen::Index, double>> expected{
      {0, 1, 0.3}, {0, 2, 0.2}, {2, 1, 0.6}};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(above[i].from, std::get<0>(expected[i])) << i;
    EXPECT_EQ(above[i].to, std::get<1>(expected[i])) << i;
    EXPECT_EQ(above[i].probability, std::get<2>(expected[i])) << i;
  }
  // At 0 every non-zero off-diagonal entry is drawn; the diagonal never is.
  const auto all = transitions_above(a, 0.0);
  ASSERT_EQ(all.size(), 5u);
  EXPECT_EQ(all[2].from, 1);
  EXPECT_EQ(all[2].to, 0);
  EXPECT_TRUE(transitions_above(a, 0.6).empty());
}

// Three input coordinates, the identity basis on the first two (so a frame's reduced vector is
// its first two coordinates minus the mean's), eigenvalues 6, 3, 1 (energy 0.6, 0.9, 1).
Eigenspace known_space() {
  MatrixXd basis = MatrixXd::Zero(3, 2);
  basis(0, 0) = basis(1, 1) = 1.0;
  return Eigenspace(Eigen::Vector3d(10, 20, 30), basis, Eigen::Vector3d(6, 3, 1));
}

// State 0 at (0, 0) with diag(4, 1), state 1 at (100, 0) with [5 4; 4 5]: 100 mm apart with
// variances of a few mm², so a frame on a state's mean is decoded as that state whatever A says.
GaussianHmm two_state_hmm() {
  Matrix2d rotated;
  rotated << 5, 4, 4, 5;
  MatrixXd a(2, 2);
  a << 0.9, 0.1, 0.2, 0.8;
  return GaussianHmm(Vector2d(0.5, 0.5), a,
                     GaussianEmission({Gaussian(Vector2d(0, 0), Vector2d(4, 1).asDiagonal()),
                                       Gaussian(Vector2d(100, 0), rotated)},
                                      CovarianceType::Full));
}

MatrixXd frames_on(const std::vector<int>& states) {
  MatrixXd out = MatrixXd::Zero(static_cast<Eigen::Index>(states.size()), 2);
  for (std::size_t t = 0; t < states.size(); ++t)
    out(static_cast<Eigen::Index>(t), 0) = 100.0 * states[t];
  return out;
}

TEST(ModelPictures, EllipsesEnergyAndTransitionsOfAHandBuiltHmm) {
  ModelPictureOptions options;
  options.sigma = 2.0;
  options.outline_points = 4;
  options.transition_threshold = 0.15;
  const ModelPictures p = model_pictures(known_space(), two_state_hmm(), {}, options);
  EXPECT_EQ(p.states, 2);
  EXPECT_EQ(p.dims, 2);
  EXPECT_EQ(p.sigma, 2.0);
  EXPECT_EQ(p.transition_threshold, 0.15);
  ASSERT_EQ(p.energy_curve.size(), 3u);
  EXPECT_NEAR(p.energy_curve[0], 0.6, 1e-12);
  EXPECT_NEAR(p.energy_curve[1], 0.9, 1e-12);
  EXPECT_NEAR(p.energy_curve[2], 1.0, 1e-12);
  EXPECT_NEAR(p.kept_energy, 0.9, 1e-12);

  ASSERT_EQ(p.ellipses.size(), 2u);
  EXPECT_EQ(p.ellipses[0].state, 0);
  EXPECT_EQ(p.ellipses[1].state, 1);
  expect_point(p.ellipses[0].mean, 0.0, 0.0, "mean 0");
  expect_point(p.ellipses[1].mean, 100.0, 0.0, "mean 1");
  // State 0 at 2σ: semi-axes 4 along x, 2 along y.
  ASSERT_EQ(p.ellipses[0].outline.size(), 4u);
  expect_point(p.ellipses[0].outline[0], 4.0, 0.0, "state 0, θ = 0");
  expect_point(p.ellipses[0].outline[1], 0.0, 2.0, "state 0, θ = π/2");
  // State 1 at 2σ: semi-axis 6 along (1, 1)/√2.
  const double h = 1.0 / std::sqrt(2.0);
  expect_point(p.ellipses[1].outline[0], 100.0 + 6 * h, 6 * h, "state 1, θ = 0");

  // Only 0.2 (1 → 0) is above 0.15.
  ASSERT_EQ(p.transitions.size(), 1u);
  EXPECT_EQ(p.transitions[0].from, 1);
  EXPECT_EQ(p.transitions[0].to, 0);
  EXPECT_EQ(p.transitions[0].probability, 0.2);
  EXPECT_EQ(p.transition, two_state_hmm().transition());
  EXPECT_TRUE(p.points.empty());
  EXPECT_EQ(p.frames_total, 0);
}

TEST(ModelPictures, EveryFrameIsAPointWithItsViterbiState) {
  const std::vector<MatrixXd> sequences{frames_on({0, 0, 1, 1, 0}), frames_on({1, 1, 1})};
  const ModelPictures p = model_pictures(known_space(), two_state_hmm(), sequences);
  EXPECT_EQ(p.frames_total, 8);
  ASSERT_EQ(p.points.size(), 8u);
  EXPECT_EQ(p.point_state, (std::vector<Eigen::Index>{0, 0, 1, 1, 0, 1, 1, 1}));
  EXPECT_EQ(p.point_sequence, (std::vector<Eigen::Index>{0, 0, 0, 0, 0, 1, 1, 1}));
  EXPECT_EQ(p.point_frame, (std::vector<Eigen::Index>{0, 1, 2, 3, 4, 0, 1, 2}));
  expect_point(p.points[2], 100.0, 0.0, "frame 2 of sequence 0");
  expect_point(p.points[4], 0.0, 0.0, "frame 4 of sequence 0");
}

TEST(ModelPictures, AboveMaxPointsEveryCeilNOverMaxThFrameIsKeptCountedAcrossSequences) {
  // 8 frames (the empty sequence adds none), max 3: every ⌈8/3⌉ = 3rd frame of the
  // concatenation, i.e. frames 0, 3, 6 = sequence 0 frames 0 and 3, sequence 2 frame 1.
  const std::vector<MatrixXd> sequences{frames_on({0, 0, 1, 1, 0}), MatrixXd(0, 2),
                                        frames_on({1, 1, 1})};
  ModelPictureOptions options;
  options.max_points = 3;
  const ModelPictures p = model_pictures(known_space(), two_state_hmm(), sequences, options);
  EXPECT_EQ(p.frames_total, 8);
  ASSERT_EQ(p.points.size(), 3u);
  EXPECT_EQ(p.point_sequence, (std::vector<Eigen::Index>{0, 0, 2}));
  EXPECT_EQ(p.point_frame, (std::vector<Eigen::Index>{0, 3, 1}));
  EXPECT_EQ(p.point_state, (std::vector<Eigen::Index>{0, 1, 1}));
  expect_point(p.points[1], 100.0, 0.0, "sequence 0 frame 3");

  // Exactly max_points frames: all kept.
  options.max_points = 8;
  EXPECT_EQ(model_pictures(known_space(), two_state_hmm(), sequences, options).points.size(), 8u);
}

TEST(ModelPictures, WrongWidthsAndBadOptionsAreRefused) {
  const std::vector<MatrixXd> wide{MatrixXd::Zero(4, 3)};
  EXPECT_THROW(model_pictures(known_space(), two_state_hmm(), wide), DimensionError);
  // A 1-D eigenspace under a 2-D HMM.
  const Eigenspace one_d(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0),
                         Eigen::Vector3d(6, 3, 1));
  EXPECT_THROW(model_pictures(one_d, two_state_hmm(), {}), DimensionError);

  const auto refused = [](auto change) {
    ModelPictureOptions options;
    change(options);
    EXPECT_THROW(model_pictures(known_space(), two_state_hmm(), {}, options), InvalidArgument);
  };
  refused([](ModelPictureOptions& o) { o.sigma = 0.0; });
  refused([](ModelPictureOptions& o) { o.transition_threshold = 1.0; });
  refused([](ModelPictureOptions& o) { o.transition_threshold = -0.1; });
  refused([](ModelPictureOptions& o) { o.outline_points = 2; });
  refused([](ModelPictureOptions& o) { o.max_points = 0; });
}

TEST(ModelPictures, OneDimensionalModelIsDrawnOnTheXAxis) {
  const Eigenspace one_d(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0),
                         Eigen::Vector3d(6, 3, 1));
  const GaussianHmm hmm(
      Vector2d(0.5, 0.5), Matrix2d::Constant(0.5),
      GaussianEmission({Gaussian(VectorXd::Constant(1, -50.0), MatrixXd::Constant(1, 1, 9.0)),
                        Gaussian(VectorXd::Constant(1, 50.0), MatrixXd::Constant(1, 1, 9.0))},
                       CovarianceType::Full));
  MatrixXd frames(2, 1);
  frames << 50.0, -50.0;
  ModelPictureOptions options;
  options.outline_points = 4;
  const ModelPictures p = model_pictures(one_d, hmm, std::vector<MatrixXd>{frames}, options);
  expect_point(p.ellipses[1].mean, 50.0, 0.0, "mean 1");
  // The variance 9 along x, none along y: a segment from −3 to +3 about the mean.
  expect_point(p.ellipses[1].outline[0], 53.0, 0.0, "θ = 0");
  expect_point(p.ellipses[1].outline[1], 50.0, 0.0, "θ = π/2");
  expect_point(p.points[0], 50.0, 0.0, "frame 0");
  EXPECT_EQ(p.point_state, (std::vector<Eigen::Index>{1, 0}));
}

TEST(ModelPictures, MotionModelClipsAreProjectedIntoItsEigenspace) {
  MotionModel model;
  model.points = {"p"};
  model.frame = CoordinateFrame::Room;
  model.eigenspace = known_space();
  model.hmm = two_state_hmm();
  MotionClip clip;
  clip.point_names = {"p"};
  clip.positions_mm.resize(3, 3);
  // Minus the mean (10, 20, 30) and dropping the third coordinate: (0, 0), (100, 0), (0, 0).
  clip.positions_mm << 10, 20, 30,  //
      110, 20, 99,                  //
      10, 20, -5;
  const ModelPictures p = model_pictures(model, std::vector<MotionClip>{clip});
  EXPECT_EQ(p.label, "motion model");
  ASSERT_EQ(p.points.size(), 3u);
  expect_point(p.points[0], 0.0, 0.0, "frame 0");
  expect_point(p.points[1], 100.0, 0.0, "frame 1");
  EXPECT_EQ(p.point_state, (std::vector<Eigen::Index>{0, 1, 0}));

  MotionClip two_points = clip;
  two_points.point_names = {"p", "q"};
  two_points.positions_mm = MatrixXd::Zero(3, 6);
  EXPECT_THROW(model_pictures(model, std::vector<MotionClip>{two_points}), DimensionError);
}

TEST(ModelPictures, JsonHoldsThePicturesUnderThePageNames) {
  ModelPictureOptions options;
  options.outline_points = 4;
  ModelPictures p = model_pictures(known_space(), two_state_hmm(),
                                   std::vector<MatrixXd>{frames_on({1, 0})}, options);
  p.label = "tiny";
  const nlohmann::json j = p.to_json();
  EXPECT_EQ(j["label"], "tiny");
  EXPECT_EQ(j["states"], 2);
  EXPECT_EQ(j["dims"], 2);
  EXPECT_EQ(j["frames_total"], 2);
  EXPECT_EQ(j["points"]["x"], nlohmann::json::array({100.0, 0.0}));
  EXPECT_EQ(j["points"]["y"], nlohmann::json::array({0.0, 0.0}));
  EXPECT_EQ(j["points"]["state"], nlohmann::json::array({1, 0}));
  EXPECT_EQ(j["points"]["sequence"], nlohmann::json::array({0, 0}));
  EXPECT_EQ(j["points"]["frame"], nlohmann::json::array({0, 1}));
  ASSERT_EQ(j["ellipses"].size(), 2u);
  EXPECT_EQ(j["ellipses"][1]["state"], 1);
  EXPECT_EQ(j["ellipses"][1]["mean"], nlohmann::json::array({100.0, 0.0}));
  EXPECT_EQ(j["ellipses"][0]["x"].size(), 4u);
  EXPECT_NEAR(j["ellipses"][0]["x"][0].get<double>(), 2.0, kTight);  // 1σ of variance 4
  EXPECT_EQ(j["transitions"].size(), 2u);                            // 0.1 and 0.2, both above 0.01
  EXPECT_EQ(j["transitions"][1], (nlohmann::json{{"from", 1}, {"to", 0}, {"p", 0.2}}));
  EXPECT_EQ(j["transition_matrix"], nlohmann::json::parse("[[0.9, 0.1], [0.2, 0.8]]"));
  EXPECT_NEAR(j["kept_energy"].get<double>(), 0.9, 1e-12);
  EXPECT_EQ(j["energy_curve"].size(), 3u);
}

// Every bad option is its own problem, and the pictures refuse them all at once.
TEST(ModelPictures, OptionsListEveryProblem) {
  EXPECT_TRUE(ModelPictureOptions{}.problems().empty());
  ModelPictureOptions options;
  options.sigma = std::numeric_limits<double>::infinity();
  options.transition_threshold = 1.0;
  options.outline_points = 2;
  options.max_points = 0;
  const std::vector<std::string> p = options.problems();
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0], "sigma must be finite and > 0, got inf");
  EXPECT_EQ(p[1], "transition threshold must be in [0, 1), got 1");
  EXPECT_EQ(p[2], "outline points must be ≥ 3, got 2");
  EXPECT_EQ(p[3], "max points must be ≥ 1, got 0");
  try {
    model_pictures(known_space(), two_state_hmm(), {}, options);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("model pictures: sigma must be", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace duet
