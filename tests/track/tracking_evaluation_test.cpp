// evaluate_tracking's error decomposition (issue #5): the floor, the root and the pose error.
// References worked out independently of the tracker: a training frame lies in the span of an
// eigenspace that keeps every component, so its floor (the nearest expressible body) is the
// truth itself; and the triangle inequality ties the three errors of every frame together.
#include "duet/track/tracking_evaluation.hpp"

#include <gtest/gtest.h>

#include "duet/io/clip_ops.hpp"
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
  options.frame = PoseFrame::Body;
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

}  // namespace
}  // namespace duet
