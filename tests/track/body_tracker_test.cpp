// The body tracker on synthetic frames of real CMU motion rendered through a known camera: the
// particle filter's estimate stays near the truth. The held-out accuracy figures are measured
// by `duet eval track`; this test checks the machinery with a bound loose enough for a
// monocular tracker (a wrong heading or a lost person is far above it).
#include "duet/track/body_tracker.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "cmu_walk.hpp"
#include "duet/body/body_model.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/io/motion_file.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/vision/camera_rig.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

struct SyntheticScene {
  MotionClip clip;    // CMU joints, 30 fps
  MotionModel model;  // body frame
  Camera camera;
};

SyntheticScene make_scene() {
  SyntheticScene scene;
  test::CmuWalk walk = test::cmu_walk_and_model();
  scene.model = std::move(walk.model);
  scene.clip = std::move(walk.clip);
  const MotionClip& a = scene.clip;
  const Eigen::Vector3d root = a.point(0, a.index_of("Hips"));
  scene.camera = look_at_camera(320, 240, 300.0, root + Eigen::Vector3d(2500.0, 400.0, 3500.0),
                                Eigen::Vector3d(root.x(), 900.0, root.z()));
  return scene;
}

TEST(BodyTracker, FollowsSyntheticFramesOfRealMotion) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const SyntheticScene scene = make_scene();
  BodyTrackerOptions options;
  options.annealing.layers = 6;
  options.annealing.particles = 128;
  options.annealing.seed = 2;
  BodyTracker tracker(scene.camera, scene.model, options);
  BodyRenderer renderer(scene.camera);
  const auto mapping = *find_vertex_mapping(scene.clip.point_names);
  const MotionClip truth = body_vertices(scene.clip, mapping);

  tracker.initialise(tracker.state_from_pose(scene.clip.positions_mm.row(0).transpose()));
  double total_error = 0.0;
  const int frames = 12;
  for (int f = 0; f < frames; ++f) {
    const auto cones = body_cones(body_vertex_matrix(truth, f), options.body_size);
    const RenderedBody rendered = renderer.shade(cones, ShadingOptions{});
    const TrackingObservation observation = make_observation(rendered.colour, rendered.mask);
    const TrackedFrame tracked = tracker.track(observation);
    const BodyVertexMatrix expected = body_vertex_matrix(truth, f);
    double error = 0.0;
    for (int v = 0; v < kBodyVertexCount; ++v) {
      error += (tracked.vertices_mm.col(v) - expected.col(v)).norm();
    }
    total_error += error / kBodyVertexCount;
    EXPECT_EQ(tracked.report.evaluations, 6 * 128);
  }
  const double mean_error = total_error / frames;
  // 150 mm: far below a lost track (> 400 mm) or a body turned round (> 300 mm), above what a
  // 6 × 128 filter on 8 training states reaches frame to frame.
  EXPECT_LT(mean_error, 150.0) << "mean vertex error " << mean_error << " mm";
}

// The ground-contact term by hand: after initialise(s), a state differing from s only in its
// height by h costs ground_weight · (h / 100 mm)² more than without the term, and s nothing.
TEST(BodyTracker, GroundContactTermIsTheSquaredLiftOfTheLowestFoot) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const SyntheticScene scene = make_scene();
  BodyTrackerOptions without;
  without.ground_weight = 0.0;
  BodyTrackerOptions with = without;
  with.ground_weight = 0.7;
  BodyTracker plain(scene.camera, scene.model, without);
  BodyTracker grounded(scene.camera, scene.model, with);
  const BodyState start = plain.state_from_pose(scene.clip.positions_mm.row(0).transpose());
  plain.initialise(start);
  grounded.initialise(start);
  BodyRenderer renderer(scene.camera);
  const auto mapping = *find_vertex_mapping(scene.clip.point_names);
  const MotionClip truth = body_vertices(scene.clip, mapping);
  const RenderedBody rendered =
      renderer.shade(body_cones(body_vertex_matrix(truth, 0), without.body_size), ShadingOptions{});
  const TrackingObservation observation = make_observation(rendered.colour, rendered.mask);
  EXPECT_NEAR(grounded.energy(start, observation), plain.energy(start, observation), 1e-12);
  for (const double lift : {-150.0, 80.0, 250.0}) {
    BodyState moved = start;
    moved.height_mm += lift;
    EXPECT_NEAR(grounded.energy(moved, observation) - plain.energy(moved, observation),
                0.7 * (lift / 100.0) * (lift / 100.0), 1e-9)
        << "lift " << lift << " mm";
  }
}

TEST(BodyTracker, StateFromPoseRecoversPositionAndHeading) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const SyntheticScene scene = make_scene();
  BodyTracker tracker(scene.camera, scene.model, BodyTrackerOptions{});
  const Eigen::VectorXd pose = scene.clip.positions_mm.row(5).transpose();
  const BodyState state = tracker.state_from_pose(pose);
  const Eigen::VectorXd rebuilt = tracker.world_pose(state);
  // Reconstruction through the kept PCA space (≥ 90 % energy) stays within 60 mm a point on
  // average for a training frame; the root's ground position is exact up to that.
  const Eigen::Index points = pose.size() / 3;
  double error = 0.0;
  for (Eigen::Index p = 0; p < points; ++p)
    error += (pose.segment<3>(3 * p) - rebuilt.segment<3>(3 * p)).norm();
  EXPECT_LT(error / static_cast<double>(points), 60.0);
}

// The depth failure (docs/track.md §Energy): a held-out squat seen from an elevated, distant camera
// (as the demo's PETS view) is also roughly explained by a standing body further along the viewing
// ray. The true squat must cost less than the best such standing body. With the HMM state's
// density in the energy (the old prior_weight of 0.02) the ranking flipped: the true pose lies
// far outside the narrow state Gaussians and its prior term alone exceeds the image terms'
// whole difference, which is what made the tracker keep standing and slide away.
TEST(BodyTracker, RanksAHeldOutSquatBelowADepthShiftedStandingBody) {
  DUET_REQUIRE_DATA("cmu/22_14.bvh");
  ReadOptions read;
  read.mm_per_unit = kCmuUnitMm;
  const auto load = [&](const char* name) {
    MotionClip c = read_motion(test::data_dir() / "cmu" / name, read).clip;
    return resample(slice_frames(c, 1), 30.0);  // frame 0 is the added T-pose
  };
  const MotionClip squats = load("22_14.bvh");
  const Eigen::Index half = squats.frames() / 2;
  MotionModelOptions options;
  options.frame = CoordinateFrame::Body;
  options.eigenspace.energy = 0.97;
  options.hmm.states = 8;
  options.hmm.baum_welch.max_iterations = 20;
  const MotionModel model =
      train_motion_model({load("18_01.bvh"), slice_frames(squats, 0, half)}, options);
  const MotionClip held_out = slice_frames(squats, half);
  // The held-out frame of the lowest pelvis (the bottom of a squat) and the first frame.
  const Eigen::Index hips = held_out.index_of("Hips");
  Eigen::Index bottom = 0;
  for (Eigen::Index f = 0; f < held_out.frames(); ++f) {
    if (held_out.point(f, hips).y() < held_out.point(bottom, hips).y()) bottom = f;
  }
  const Eigen::Vector3d root = held_out.point(bottom, hips);
  ASSERT_LT(root.y(), held_out.point(0, hips).y() - 400.0) << "frame " << bottom << " is no squat";
  // 17 m away and 7 m up, like the PETS camera over the demo's spot.
  const Eigen::Vector3d eye = root + Eigen::Vector3d(12000.0, 7000.0, 12000.0);
  const Camera camera =
      look_at_camera(384, 288, 1100.0, eye, Eigen::Vector3d(root.x(), 800.0, root.z()));
  const auto mapping = *find_vertex_mapping(held_out.point_names);
  const MotionClip truth = body_vertices(held_out, mapping);
  const BodySize size = default_body_size();
  const RenderedBody rendered = BodyRenderer(camera).shade(
      body_cones(body_vertex_matrix(truth, bottom), size), ShadingOptions{});
  const TrackingObservation observation = make_observation(rendered.colour, rendered.mask);

  const auto energies = [&](const BodyTrackerOptions& tracker_options) {
    const BodyTracker tracker(camera, model, tracker_options);
    BodyState squat = tracker.state_from_pose(held_out.positions_mm.row(bottom).transpose());
    // The label whose Gaussian is nearest: the kindest the prior term can be to the truth.
    double nearest = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < model.hmm.states(); ++j) {
      const double d = model.hmm.emission().state(j).mahalanobis_squared(squat.coefficients);
      if (d < nearest) {
        nearest = d;
        squat.hmm_state = static_cast<int>(j);
      }
    }
    // Standing (held-out frame 0's pose) at the squat's place and heading, then moved away from
    // the camera along the ground in 100 mm steps up to 2.5 m; the best of these.
    BodyState standing = tracker.state_from_pose(held_out.positions_mm.row(0).transpose());
    standing.heading_rad = squat.heading_rad;
    Eigen::Vector2d away(squat.x_mm - eye.x(), squat.z_mm - eye.z());
    away.normalize();
    double best_standing = std::numeric_limits<double>::infinity();
    for (int step = 0; step <= 25; ++step) {
      standing.x_mm = squat.x_mm + 100.0 * step * away.x();
      standing.z_mm = squat.z_mm + 100.0 * step * away.y();
      best_standing = std::min(best_standing, tracker.energy(standing, observation));
    }
    return std::pair{tracker.energy(squat, observation), best_standing};
  };

  const auto [squat_energy, standing_energy] = energies(BodyTrackerOptions{});
  EXPECT_LT(squat_energy, standing_energy)
      << "squat " << squat_energy << ", standing " << standing_energy;
  BodyTrackerOptions with_state_density;
  with_state_density.prior_weight = 0.02;
  const auto [squat_with_prior, standing_with_prior] = energies(with_state_density);
  EXPECT_GT(squat_with_prior, standing_with_prior)
      << "the state density no longer outweighs the image; prior_weight's comment is stale (squat "
      << squat_with_prior << ", standing " << standing_with_prior << ")";
  RecordProperty("energies",
                 fmt::format("squat {:.3f} standing {:.3f}; with prior {:.3f} {:.3f}", squat_energy,
                             standing_energy, squat_with_prior, standing_with_prior));
}

TEST(BodyTracker, RejectsARoomFrameModel) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  SyntheticScene scene = make_scene();
  scene.model.frame = CoordinateFrame::Room;
  EXPECT_THROW(BodyTracker(scene.camera, scene.model, BodyTrackerOptions{}),
               ::duet::InvalidArgument);
}

}  // namespace
}  // namespace duet
