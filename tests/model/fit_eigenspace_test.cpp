// fit_eigenspace (thesis §4.3.1), the eigenspace half of a motion model on its own:
// a hand-worked pooled fit of two clips, the models that are built on it (train_motion_model,
// train_combined_motion_model) keeping exactly its eigenspace, and the clips it refuses.
#include <gtest/gtest.h>

#include <random>

#include "duet/io/error.hpp"
#include "duet/model/combined_hmm.hpp"
#include "duet/model/motion_model.hpp"

namespace duet {
namespace {

MotionClip one_point_clip(std::initializer_list<double> xs) {
  MotionClip clip;
  clip.point_names = {"p"};
  clip.fps = 30.0;
  clip.positions_mm = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(xs.size()), 3);
  Eigen::Index f = 0;
  for (const double x : xs) clip.positions_mm(f++, 0) = x;
  return clip;
}

// Two clips of one point moving along x: pooled x = 0, 2, 4, 6, so μ = (3, 0, 0) and the sample
// variance along x is (9 + 1 + 1 + 9) / 3 = 20/3, the other two eigenvalues 0. One component
// holds all the energy; its sign rule (largest component positive) makes it +e_x, so the
// projections are x − 3: clip 1 → (−3, −1), clip 2 → (1, 3).
TEST(FitEigenspace, PoolsTheClipsAndProjectsEachByHand) {
  const std::vector<MotionClip> clips = {one_point_clip({0.0, 2.0}), one_point_clip({4.0, 6.0})};
  const FittedEigenspace fitted = fit_eigenspace(clips, CoordinateFrame::Room, EigenspaceOptions{});
  EXPECT_EQ(fitted.points, std::vector<std::string>{"p"});
  EXPECT_DOUBLE_EQ(fitted.fps, 30.0);
  EXPECT_EQ(fitted.frame, CoordinateFrame::Room);
  ASSERT_EQ(fitted.eigenspace.dims(), 1);
  const double tol = 1e-12;  // a 3 × 3 symmetric eigenproblem: rounding only
  EXPECT_NEAR(fitted.eigenspace.mean()(0), 3.0, tol);
  EXPECT_NEAR(fitted.eigenspace.mean()(1), 0.0, tol);
  EXPECT_NEAR(fitted.eigenspace.eigenvalues()(0), 20.0 / 3.0, tol);
  EXPECT_NEAR(fitted.eigenspace.basis()(0, 0), 1.0, tol);
  ASSERT_EQ(fitted.sequences.size(), 2u);
  ASSERT_EQ(fitted.sequences[0].rows(), 2);
  ASSERT_EQ(fitted.sequences[0].cols(), 1);
  EXPECT_NEAR(fitted.sequences[0](0, 0), -3.0, tol);
  EXPECT_NEAR(fitted.sequences[0](1, 0), -1.0, tol);
  EXPECT_NEAR(fitted.sequences[1](0, 0), 1.0, tol);
  EXPECT_NEAR(fitted.sequences[1](1, 0), 3.0, tol);
}

// A random walk of two points, long enough for a few HMM states per part.
MotionClip random_clip(std::uint64_t seed, Eigen::Index frames) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> step(0.0, 5.0);
  MotionClip clip;
  clip.point_names = {"a", "b"};
  clip.positions_mm.resize(frames, 6);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  for (Eigen::Index f = 0; f < frames; ++f) {
    for (Eigen::Index d = 0; d < 6; ++d) x(d) += step(rng) * static_cast<double>(d + 1);
    clip.positions_mm.row(f) = x.transpose();
  }
  return clip;
}

void expect_same_eigenspace(const Eigenspace& a, const Eigenspace& b) {
  // Both come from the same deterministic fit of the same frames: equal bit for bit.
  EXPECT_EQ(a.mean(), b.mean());
  EXPECT_EQ(a.basis(), b.basis());
  EXPECT_EQ(a.eigenvalues(), b.eigenvalues());
}

TEST(FitEigenspace, IsTheEigenspaceOfTheModelsBuiltOnIt) {
  const std::vector<MotionClip> clips = {random_clip(1, 40), random_clip(2, 40)};
  EigenspaceOptions space;
  space.dims = 3;
  const FittedEigenspace fitted = fit_eigenspace(clips, CoordinateFrame::Room, space);

  MotionModelOptions options;
  options.frame = CoordinateFrame::Room;
  options.eigenspace = space;
  options.hmm.states = 3;
  options.hmm.baum_welch.seed = 4;
  const MotionModel model = train_motion_model(clips, options);
  expect_same_eigenspace(model.eigenspace, fitted.eigenspace);
  // The HMM is trained on exactly the fitted sequences: the same training by hand agrees.
  const GaussianHmm by_hand = GaussianHmm::train(fitted.sequences, options.hmm);
  EXPECT_EQ(model.hmm.transition(), by_hand.transition());
  EXPECT_EQ(model.hmm.initial(), by_hand.initial());

  CombinedHmmOptions combined_options;
  combined_options.states_per_part = {2, 2};
  const MotionModel combined = train_combined_motion_model(clips, {20}, options, combined_options);
  expect_same_eigenspace(combined.eigenspace, fitted.eigenspace);
  EXPECT_EQ(combined.hmm.states(), 4);
}

TEST(FitEigenspace, RefusesNoClipsOtherPointsAndOtherRates) {
  EXPECT_THROW(fit_eigenspace({}, CoordinateFrame::Room, EigenspaceOptions{}), InvalidArgument);
  MotionClip renamed = one_point_clip({4.0, 6.0});
  renamed.point_names = {"q"};
  try {
    fit_eigenspace({one_point_clip({0.0, 2.0}), renamed}, CoordinateFrame::Room,
                   EigenspaceOptions{});
    FAIL() << "other points were accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("clip 1 has other points"), std::string::npos) << e.what();
  }
  MotionClip faster = one_point_clip({4.0, 6.0});
  faster.fps = 120.0;
  try {
    fit_eigenspace({one_point_clip({0.0, 2.0}), faster}, CoordinateFrame::Room,
                   EigenspaceOptions{});
    FAIL() << "another rate was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("120 fps"), std::string::npos) << e.what();
  }
  // One frame in all has no principal direction (Eigenspace::fit's own error).
  EXPECT_THROW(fit_eigenspace({one_point_clip({1.0})}, CoordinateFrame::Room, EigenspaceOptions{}),
               NumericalError);
}

// A motion model's options hold the eigenspace's and the HMM's problems, named as there, and
// train_motion_model refuses them before it looks at the clips.
TEST(FitEigenspace, MotionModelOptionsListTheirPartsProblems) {
  EXPECT_TRUE(MotionModelOptions{}.problems().empty());
  MotionModelOptions options;
  options.eigenspace.energy = 2.0;
  options.hmm.states = 0;
  const std::vector<std::string> p = options.problems();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], "energy share must be in (0, 1], got 2");
  EXPECT_EQ(p[1], "states must be ≥ 1, got 0");
  try {
    train_motion_model({}, options);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "motion model options: " + p[0] + "; " + p[1]);
  }
}

}  // namespace
}  // namespace duet
