// evaluate_tracking's error decomposition: the floor, the root and the pose error.
// References worked out independently of the tracker: a training frame lies in the span of an
// eigenspace that keeps every component, so its floor (the nearest expressible body) is the
// truth itself; and the triangle inequality ties the three errors of every frame together.
#include "duet/track/tracking_evaluation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "duet/body/body_model.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/io/motion_file.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

TEST(TrackingEvaluation, FloorIsExactForAFullEigenspaceAndErrorsObeyTheTriangleInequality) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  ReadOptions read;
  read.mm_per_unit = kCmuUnitMm;
  const MotionClip clip = slice_frames(
      resample(slice_frames(read_motion(test::data_dir() / "cmu/18_01.bvh", read).clip, 1), 30.0),
      0, 40);
  MotionModelOptions options;
  options.frame = CoordinateFrame::Body;
  options.eigenspace.energy = 1.0;
  options.hmm.states = 2;
  options.hmm.baum_welch.max_iterations = 3;
  const MotionModel model = train_motion_model({clip}, options);

  BodyTrackerOptions tracker;
  tracker.annealing.layers = 2;
  tracker.annealing.particles = 16;
  SyntheticTrackingOptions synthetic;
  synthetic.max_frames = 5;
  const TrackingEvaluation e =
      evaluate_tracking(clip, default_evaluation_camera(clip), model, tracker, synthetic);
  ASSERT_EQ(e.error_mm.size(), 5);
  for (Eigen::Index f = 0; f < e.error_mm.size(); ++f) {
    EXPECT_LT(e.floor_error_mm[f], 0.5) << "frame " << f;
    EXPECT_TRUE(std::isfinite(e.estimate_energy[f]) && std::isfinite(e.floor_energy[f]));
    // Per vertex |est − truth| ≤ |aligned − truth| + |offset| and back; the means follow.
    EXPECT_LE(e.error_mm[f], e.pose_error_mm[f] + e.root_error_mm[f] + 1e-9) << "frame " << f;
    EXPECT_LE(e.pose_error_mm[f], e.error_mm[f] + e.root_error_mm[f] + 1e-9) << "frame " << f;
    EXPECT_GE(e.root_error_mm[f], 0.0);
  }
}

MotionClip walk_vertices(Eigen::Index frames) {
  ReadOptions read;
  read.mm_per_unit = kCmuUnitMm;
  const MotionClip clip = slice_frames(
      resample(slice_frames(read_motion(test::data_dir() / "cmu/18_01.bvh", read).clip, 1), 30.0),
      0, frames);
  return body_vertices(clip, *find_vertex_mapping(clip.point_names));
}

double bone_mm(const MotionClip& c, Eigen::Index f, const char* a, const char* b) {
  return (c.point(f, c.index_of(a)) - c.point(f, c.index_of(b))).norm();
}

double lowest_foot_mm(const MotionClip& c, Eigen::Index f) {
  double lowest = 1e300;
  for (const char* v : {"left_ankle", "left_toe", "right_ankle", "right_toe"})
    lowest = std::min(lowest, c.point(f, c.index_of(v)).y());
  return lowest;
}

// The variation's definition checked point by point: each limb bone × its scale, trunk bones
// unchanged up to the stature scale, the lowest foot at its own height × the stature scale (the
// scaling pivot lies on the floor), the head top at the asked stature at frame 0.
TEST(BodyVariation, ScalesLimbsKeepsTheFootOnTheFloorAndReachesTheStature) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const MotionClip truth = walk_vertices(30);
  BodyVariation v;
  v.stature_mm = 1900.0;
  v.leg_scale = 1.08;
  v.arm_scale = 0.93;
  const MotionClip varied = vary_body(truth, v);
  ASSERT_EQ(varied.frames(), truth.frames());
  EXPECT_NEAR(varied.point(0, varied.index_of("head_top")).y(), 1900.0, 1e-6);
  // The stature scale s: the head top's height after the limb change, against 1900.
  BodyVariation limbs_only = v;
  limbs_only.stature_mm = 0.0;
  const MotionClip limbs = vary_body(truth, limbs_only);
  const double s = 1900.0 / limbs.point(0, limbs.index_of("head_top")).y();
  for (Eigen::Index f = 0; f < truth.frames(); f += 7) {
    for (const auto& [a, b] :
         {std::pair{"left_hip", "left_knee"}, std::pair{"right_knee", "right_ankle"},
          std::pair{"left_ankle", "left_toe"}}) {
      EXPECT_NEAR(bone_mm(varied, f, a, b), s * 1.08 * bone_mm(truth, f, a, b), 1e-6) << a;
    }
    for (const auto& [a, b] :
         {std::pair{"left_shoulder", "left_elbow"}, std::pair{"right_wrist", "right_hand"}}) {
      EXPECT_NEAR(bone_mm(varied, f, a, b), s * 0.93 * bone_mm(truth, f, a, b), 1e-6) << a;
    }
    EXPECT_NEAR(bone_mm(varied, f, "neck", "pelvis"), s * bone_mm(truth, f, "neck", "pelvis"),
                1e-6);
    EXPECT_NEAR(lowest_foot_mm(varied, f), s * lowest_foot_mm(truth, f), 1e-6) << "frame " << f;
  }
  EXPECT_TRUE(BodyVariation{}.is_identity());
  EXPECT_FALSE(v.is_identity());
  const MotionClip same = vary_body(truth, BodyVariation{});
  EXPECT_EQ((same.positions_mm - truth.positions_mm).cwiseAbs().maxCoeff(), 0.0);
}

TEST(BodyVariation, RandomBodiesAreSeededAndInsideTheirRanges) {
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const BodyVariation v = random_body_variation(seed);
    EXPECT_GE(v.stature_mm, 1550.0);
    EXPECT_LE(v.stature_mm, 1950.0);
    EXPECT_GE(v.leg_scale, 0.9);
    EXPECT_LE(v.leg_scale, 1.1);
    EXPECT_GE(v.arm_scale, 0.9);
    EXPECT_LE(v.arm_scale, 1.1);
    for (const double r : v.radius_scale) {
      EXPECT_GE(r, 0.75);
      EXPECT_LE(r, 1.25);
    }
    const BodyVariation again = random_body_variation(seed);
    EXPECT_EQ(v.stature_mm, again.stature_mm);
    EXPECT_EQ(v.radius_scale, again.radius_scale);
  }
  EXPECT_NE(random_body_variation(1).stature_mm, random_body_variation(2).stature_mm);
  const BodySize size = varied_body_size(default_body_size(), random_body_variation(3));
  const BodyVariation three = random_body_variation(3);
  EXPECT_NEAR(size.radii_mm[0].first,
              default_body_size(three.stature_mm).radii_mm[0].first * three.radius_scale[0], 1e-9);
  BodyVariationRanges bad;
  bad.limb_range = 1.5;
  EXPECT_THROW(random_body_variation(1, bad), InvalidArgument);
}

// fit_state inverts world_vertices: a state's own vertices are fitted back to it from a
// perturbed start (the coefficients are linear, the placement a rigid turn and shift).
TEST(BodyTrackerFitState, RecoversAStateFromItsOwnVertices) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  ReadOptions read;
  read.mm_per_unit = kCmuUnitMm;
  const MotionClip clip = slice_frames(
      resample(slice_frames(read_motion(test::data_dir() / "cmu/18_01.bvh", read).clip, 1), 30.0),
      0, 60);
  MotionModelOptions options;
  options.frame = CoordinateFrame::Body;
  options.hmm.states = 3;
  options.hmm.baum_welch.max_iterations = 3;
  const MotionModel model = train_motion_model({clip}, options);
  const BodyTracker tracker(default_evaluation_camera(clip), model, BodyTrackerOptions{});
  BodyState truth = tracker.state_from_pose(clip.positions_mm.row(20).transpose());
  truth.x_mm += 350.0;
  truth.heading_rad = 2.1;
  truth.height_mm = 30.0;
  truth.scale = 1.12;
  BodyState start = truth;
  start.x_mm -= 200.0;
  start.z_mm += 150.0;
  start.heading_rad += 0.4;
  start.coefficients.setZero();
  const BodyState fitted = tracker.fit_state(tracker.world_vertices(truth), start, 30);
  EXPECT_NEAR(fitted.x_mm, truth.x_mm, 0.5);
  EXPECT_NEAR(fitted.z_mm, truth.z_mm, 0.5);
  EXPECT_NEAR(fitted.height_mm, truth.height_mm, 0.5);
  EXPECT_NEAR(fitted.heading_rad, truth.heading_rad, 1e-3);
  EXPECT_NEAR(fitted.scale, truth.scale, 1e-3);
  EXPECT_LT((fitted.coefficients - truth.coefficients).cwiseAbs().maxCoeff(), 0.5);
}

}  // namespace
}  // namespace duet
