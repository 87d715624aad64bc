// The tracker's constant-velocity prediction of the ground position: a walker seen at 7.5
// frames/s (CMU 20_04, two people walking side by side, every fourth frame of 30 frames/s) moves
// far more a frame than the first layer's ground diffusion; starting each frame's search from
// the predicted step must bring the pelvis's ground error down.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/io/motion_file.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/track/body_tracker.hpp"
#include "duet/track/tracking_evaluation.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

TEST(GroundVelocity, OptionsAreValidated) {
  BodyTrackerOptions options;
  options.ground_velocity_gain = -0.5;
  EXPECT_THROW(options.validate(), InvalidArgument);
  options.ground_velocity_gain = 1.0;
  options.max_ground_speed_mm_s = std::nan("");
  EXPECT_THROW(options.validate(), InvalidArgument);
  options.max_ground_speed_mm_s = 3000.0;
  EXPECT_NO_THROW(options.validate());
  options.ground_velocity_delay_s = -1.0;
  EXPECT_THROW(options.validate(), InvalidArgument);
}

TEST(GroundVelocity, LowersTheGroundErrorOfAWalkerAtLowFrameRate) {
  DUET_REQUIRE_DATA("cmu/20_04.bvh");
  ReadOptions read;
  read.mm_per_unit = kCmuUnitMm;
  MotionClip clip =
      resample(slice_frames(read_motion(test::data_dir() / "cmu/20_04.bvh", read).clip, 1), 30.0);
  const MotionClip partner =
      resample(slice_frames(read_motion(test::data_dir() / "cmu/21_04.bvh", read).clip, 1), 30.0);
  MotionModelOptions model_options;
  model_options.frame = CoordinateFrame::Body;
  model_options.hmm.states = 8;
  model_options.hmm.baum_welch.max_iterations = 20;
  MotionModel model = train_motion_model({clip, partner}, model_options);
  const Eigen::Index frames = std::min<Eigen::Index>(clip.frames() / 4, 20);
  Eigen::MatrixXd every_fourth(frames, clip.positions_mm.cols());
  for (Eigen::Index f = 0; f < frames; ++f) every_fourth.row(f) = clip.positions_mm.row(4 * f);
  clip.positions_mm = every_fourth;
  clip.fps /= 4.0;
  model.fps = clip.fps;
  const Camera camera = evaluation_camera(clip, EvaluationView{});
  SyntheticTrackingOptions synthetic;
  synthetic.start_from_truth = true;
  const auto ground_error = [&](double gain, double delay_s = 0.0) {
    double total = 0.0;
    long counted = 0;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      BodyTrackerOptions o;
      o.annealing.layers = 6;
      o.annealing.particles = 128;
      o.annealing.seed = seed;
      o.ground_velocity_gain = gain;
      o.ground_velocity_delay_s = delay_s;
      const TrackingEvaluation e = evaluate_tracking(clip, camera, model, o, synthetic);
      const auto& names = e.truth_vertices.point_names;
      const Eigen::Index pelvis = std::find(names.begin(), names.end(), "pelvis") - names.begin();
      for (Eigen::Index f = 0; f < e.truth_vertices.frames(); ++f, ++counted) {
        const Eigen::Vector3d d =
            e.estimated_vertices.point(f, pelvis) - e.truth_vertices.point(f, pelvis);
        total += std::hypot(d.x(), d.z());
      }
    }
    return total / static_cast<double>(counted);
  };
  const double off = ground_error(0.0);
  const double on = ground_error(1.0);
  RecordProperty("ground_error_mm", fmt::format("{:.0f} off, {:.0f} with gain 1", off, on));
  // Measured: 268 mm off, 78 with gain 1 (106 with 0.5).
  EXPECT_LT(on, 0.7 * off) << "pelvis ground error " << off << " mm off, " << on << " mm on";
  // A delay longer than the clip (20 frames at 7.5 frames/s: 2.7 s) leaves the prediction off
  // for every frame: the same track as gain 0, to the bit.
  EXPECT_EQ(ground_error(1.0, 10.0), off);
  // A delay of one second holds it back for the first 8 frames only.
  const double delayed = ground_error(1.0, 1.0);
  EXPECT_NE(delayed, off);
  EXPECT_NE(delayed, on);
}

}  // namespace
}  // namespace duet
