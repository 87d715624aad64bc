// Inverse kinematics onto a skeleton (docs/body.md): a two-joint arm whose angles follow in
// closed form from the targets, a real CMU trial fitted from the rest pose and sent through the
// BVH writer and reader, missing targets, and the errors for inputs that cannot be fitted.
#include "duet/body/skeleton_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "duet/io/bvh.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/io/motion_file.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegree = std::numbers::pi / 180.0;

// A shoulder at the origin (3 rotation channels, Z Y X), an elbow L1 = 300 mm along its x, a hand
// (End Site) L2 = 250 mm further; 1 unit = 10 mm to exercise the unit scaling.
Skeleton arm_skeleton() {
  Skeleton s;
  const std::vector<Channel> zyx = {Channel::Zrotation, Channel::Yrotation, Channel::Xrotation};
  s.joints.push_back({"Shoulder", -1, Eigen::Vector3d::Zero(), zyx});
  s.joints.push_back({"Elbow", 0, Eigen::Vector3d(30, 0, 0), zyx});
  Joint hand{"Elbow_End", 1, Eigen::Vector3d(25, 0, 0), {}};
  hand.end_site = true;
  s.joints.push_back(hand);
  return s;
}

// Planar arm in the x-y plane: shoulder angle a, elbow bend b (degrees, about +z).
MotionClip arm_targets(const std::vector<std::pair<double, double>>& angles) {
  MotionClip clip;
  clip.point_names = {"Elbow", "Elbow_End"};
  clip.fps = 30.0;
  clip.positions_mm.resize(static_cast<Eigen::Index>(angles.size()), 6);
  for (std::size_t f = 0; f < angles.size(); ++f) {
    const double a = angles[f].first * kDegree, b = angles[f].second * kDegree;
    const Eigen::Vector3d elbow(300 * std::cos(a), 300 * std::sin(a), 0);
    const Eigen::Vector3d hand =
        elbow + Eigen::Vector3d(250 * std::cos(a + b), 250 * std::sin(a + b), 0);
    clip.positions_mm.row(static_cast<Eigen::Index>(f)) << elbow.transpose(), hand.transpose();
  }
  return clip;
}

TEST(SkeletonFit, TwoJointArmGivesTheClosedFormAngles) {
  // Elbow and hand in the plane z = 0 fix the upper arm's direction (shoulder Z = a, Y = 0) and
  // the forearm's (elbow Z = b, Y = 0); the twists about the bones are 0 by the mirror symmetry
  // z → −z of the problem (the rest pose lies in the plane too).
  const std::vector<std::pair<double, double>> angles = {{30, 45}, {60, 90}, {-20, 120}, {10, 5}};
  SkeletonFitOptions options;
  // Between frames the angles jump by up to 80°. The regulariser's pull, in one dimension, moves
  // the answer by s²/(J² + s²) of the jump; with s = 1e-3 mm/° and J ≥ 250 mm · π/180 = 4.4 mm/°
  // that is ≤ 5e-8 · 80° = 4e-6°, so 1e-4° is a safe bound for the solver's answer.
  options.rotation_smoothness_mm_per_degree = 1e-3;
  SkeletonFitReport report;
  const SkeletalMotion fitted =
      fit_skeleton(arm_skeleton(), 10.0, arm_targets(angles), options, &report, "arm");
  ASSERT_EQ(fitted.channel_values.rows(), 4);
  ASSERT_EQ(fitted.channel_values.cols(), 6);
  EXPECT_DOUBLE_EQ(fitted.fps, 30.0);
  EXPECT_DOUBLE_EQ(fitted.mm_per_unit, 10.0);
  for (Eigen::Index f = 0; f < 4; ++f) {
    SCOPED_TRACE(f);
    const auto& row = fitted.channel_values.row(f);
    EXPECT_NEAR(row(0), angles[static_cast<std::size_t>(f)].first, 1e-4);   // shoulder Z
    EXPECT_NEAR(row(1), 0.0, 1e-4);                                         // shoulder Y
    EXPECT_NEAR(row(2), 0.0, 1e-4);                                         // shoulder twist
    EXPECT_NEAR(row(3), angles[static_cast<std::size_t>(f)].second, 1e-4);  // elbow Z
    EXPECT_NEAR(row(4), 0.0, 1e-4);
    EXPECT_NEAR(row(5), 0.0, 1e-4);
    EXPECT_EQ(report.points_used(f), 2);
    EXPECT_GT(report.iterations(f), 0);
    // 1e-4° on a 550 mm arm is 1e-3 mm.
    EXPECT_LT(report.rms_mm(f), 1e-3);
  }
  EXPECT_EQ(report.matched_points, (std::vector<std::string>{"Elbow", "Elbow_End"}));
  EXPECT_TRUE(report.ignored_points.empty());
  EXPECT_EQ(report.frames_without_targets, 0);
}

TEST(SkeletonFit, MissingTargetsLeaveWhatTheyControlWhereItWas) {
  std::vector<std::pair<double, double>> angles = {{30, 45}, {50, 60}, {70, 10}};
  MotionClip targets = arm_targets(angles);
  // Frame 1: the hand is missing, so only the shoulder's swing is seen: the elbow's channels,
  // which only the hand depends on, must stay exactly as in frame 0. Frame 2: nothing at all.
  targets.positions_mm.block(1, 3, 1, 3).setConstant(kNaN);
  targets.positions_mm.row(2).setConstant(kNaN);
  SkeletonFitOptions options;
  options.rotation_smoothness_mm_per_degree = 1e-3;
  SkeletonFitReport report;
  const SkeletalMotion fitted = fit_skeleton(arm_skeleton(), 10.0, targets, options, &report);
  const auto& v = fitted.channel_values;
  EXPECT_NEAR(v(1, 0), 50.0, 1e-4);  // the elbow target still turns the shoulder
  for (Eigen::Index c = 3; c < 6; ++c) EXPECT_NEAR(v(1, c), v(0, c), 1e-9) << c;
  EXPECT_EQ(v.row(2), v.row(1));  // no target: the previous pose, exactly
  EXPECT_EQ(report.points_used(0), 2);
  EXPECT_EQ(report.points_used(1), 1);
  EXPECT_EQ(report.points_used(2), 0);
  EXPECT_TRUE(std::isnan(report.rms_mm(2)));
  EXPECT_EQ(report.frames_without_targets, 1);
  EXPECT_LT(report.max_point_error_mm, 1e-3);
}

TEST(SkeletonFit, WeightZeroDropsAPointAndUnknownPointsAreReported) {
  MotionClip targets = arm_targets({{30, 45}});
  targets.point_names.push_back("Tail");  // not a joint: ignored, and said so
  targets.positions_mm.conservativeResize(Eigen::NoChange, 9);
  targets.positions_mm.rightCols(3).setConstant(1.0);
  SkeletonFitOptions options;
  options.point_weights["Elbow_End"] = 0.0;
  SkeletonFitReport report;
  fit_skeleton(arm_skeleton(), 10.0, targets, options, &report);
  EXPECT_EQ(report.ignored_points, (std::vector<std::string>{"Tail"}));
  EXPECT_EQ(report.points_used(0), 1);
}

TEST(SkeletonFit, NamesThatMatchNoJointAreAClearError) {
  MotionClip targets = arm_targets({{30, 45}});
  targets.point_names = {"torso", "head"};
  try {
    fit_skeleton(arm_skeleton(), 10.0, targets, {}, nullptr, "b.csv");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("b.csv"), std::string::npos) << message;
    EXPECT_NE(message.find("none of its 2 points names a joint"), std::string::npos) << message;
    EXPECT_NE(message.find("torso"), std::string::npos) << message;
    EXPECT_NE(message.find("Shoulder"), std::string::npos) << message;
  }
}

TEST(SkeletonFit, BadOptionsAreListedTogether) {
  const MotionClip targets = arm_targets({{30, 45}});
  SkeletonFitOptions options;
  options.point_weights["Wrist"] = 1.0;
  options.point_weights["Elbow"] = -1.0;
  options.initial_channels = Eigen::VectorXd::Zero(5);
  try {
    fit_skeleton(arm_skeleton(), 10.0, targets, options, nullptr, "b.csv");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("'Wrist'"), std::string::npos) << message;
    EXPECT_NE(message.find("weight of point 'Elbow' must be ≥ 0"), std::string::npos) << message;
    EXPECT_NE(message.find("5 values for a skeleton of 6 channels"), std::string::npos) << message;
  }
}

// The problems the options alone show, without a skeleton or targets.
TEST(SkeletonFit, OptionsListTheirOwnProblems) {
  EXPECT_TRUE(SkeletonFitOptions{}.problems().empty());
  SkeletonFitOptions options;
  options.point_weights["Elbow"] = std::numeric_limits<double>::quiet_NaN();
  options.translation_smoothness = 0.0;
  options.refinement_passes = -1;
  options.initial_channels = Eigen::VectorXd::Constant(2, std::numeric_limits<double>::infinity());
  const std::vector<std::string> p = options.problems();
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0], "weight of point 'Elbow' must be ≥ 0, got nan");
  EXPECT_EQ(p[1], "translation smoothness must be positive, got 0");
  EXPECT_EQ(p[2], "refinement_passes must be ≥ 0, got -1");
  EXPECT_EQ(p[3], "initial channels must be finite");
  try {
    options.validate();
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("skeleton fit options: weight of point 'Elbow'", 0), 0u)
        << e.what();
  }
}

struct CmuCase {
  const char* file;
  bool drop_hands;  // leave out fingers, thumbs and their end sites, as a smaller model would
  double fps;  // resampled to this rate first (0: the file's 120 fps), as `duet respond` writes
};

class CmuRoundTrip : public testing::TestWithParam<CmuCase> {};

// A real trial's own joint positions, fitted from the rest pose, written as BVH, read back and
// run through forward kinematics, must land on the targets. Measured: mean distance 0.005 mm,
// largest 0.04–0.25 mm (the largest at frame 1, the jump from CMU's added T-pose to the
// capture); BVH's 6 decimals add < 1e-4 mm. Bounds: mean 0.05 mm, max 1 mm — a margin over the
// measurement, and far below what one wrong joint costs (1° at the shoulder moves the hand
// ≈ 10 mm).
TEST_P(CmuRoundTrip, FittedBvhReproducesThePositions) {
  const CmuCase c = GetParam();
  DUET_REQUIRE_DATA(std::string("cmu/") + c.file);
  ReadOptions read;
  read.mm_per_unit = kCmuUnitMm;
  std::vector<std::string> warnings;
  const SkeletalMotion original = read_bvh(test::data_dir() / "cmu" / c.file, read, warnings);
  MotionClip targets = forward_kinematics(original);
  if (c.fps > 0.0) targets = resample(targets, c.fps);
  if (c.drop_hands) {
    MotionClip kept;
    kept.fps = targets.fps;
    std::vector<Eigen::Index> keep;
    for (Eigen::Index p = 0; p < targets.points(); ++p) {
      const std::string& n = targets.point_names[static_cast<std::size_t>(p)];
      if (n.find("Finger") != std::string::npos || n.find("Index") != std::string::npos ||
          n.find("Thumb") != std::string::npos)
        continue;
      keep.push_back(p);
      kept.point_names.push_back(n);
    }
    kept.positions_mm.resize(targets.frames(), 3 * static_cast<Eigen::Index>(keep.size()));
    for (std::size_t k = 0; k < keep.size(); ++k)
      kept.positions_mm.middleCols<3>(3 * static_cast<Eigen::Index>(k)) =
          targets.positions_mm.middleCols<3>(3 * keep[k]);
    targets = kept;
  }

  SkeletonFitReport report;
  const SkeletalMotion fitted =
      fit_skeleton(original.skeleton, original.mm_per_unit, targets, {}, &report, c.file);
  EXPECT_EQ(static_cast<Eigen::Index>(report.matched_points.size()), targets.points());

  test::TempDir dir;
  write_bvh(dir / "fitted.bvh", fitted);
  const SkeletalMotion reread = read_bvh(dir / "fitted.bvh", read, warnings);
  const MotionClip positions = forward_kinematics(reread);
  ASSERT_EQ(positions.frames(), targets.frames());

  double sum = 0.0, worst = 0.0;
  long count = 0;
  for (Eigen::Index p = 0; p < targets.points(); ++p) {
    const Eigen::Index q = positions.index_of(targets.point_names[static_cast<std::size_t>(p)]);
    ASSERT_GE(q, 0);
    for (Eigen::Index f = 0; f < targets.frames(); ++f) {
      const double d = (positions.point(f, q) - targets.point(f, p)).norm();
      sum += d;
      worst = std::max(worst, d);
      ++count;
    }
  }
  const double mean = sum / static_cast<double>(count);
  RecordProperty("mean_error_mm", std::to_string(mean));
  RecordProperty("max_error_mm", std::to_string(worst));
  std::printf("%s%s%s: mean %.5f mm, max %.5f mm, fit RMS mean %.5f max %.5f, iterations %.2f\n",
              c.file, c.drop_hands ? " (no hands)" : "", c.fps > 0.0 ? " at 30 fps" : "", mean,
              worst, report.mean_rms_mm, report.max_rms_mm,
              report.iterations.cast<double>().mean());
  EXPECT_LT(mean, 0.05);
  EXPECT_LT(worst, 1.0);
  EXPECT_LT(report.max_point_error_mm, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Cmu, CmuRoundTrip,
                         testing::Values(CmuCase{"19_01.bvh", false, 0.0},
                                         CmuCase{"22_14.bvh", true, 0.0},
                                         CmuCase{"18_01.bvh", false, 30.0}),
                         [](const testing::TestParamInfo<CmuCase>& param_info) {
                           std::string name = param_info.param.file;
                           name = name.substr(0, name.find('.'));
                           return "T" + name + (param_info.param.drop_hands ? "_no_hands" : "") +
                                  (param_info.param.fps > 0.0 ? "_30fps" : "");
                         });

}  // namespace
}  // namespace duet
