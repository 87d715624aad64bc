// The body tracker on synthetic frames of real CMU motion rendered through a known camera: the
// particle filter's estimate stays near the truth. The held-out accuracy figures are measured
// by `duet eval track`; this test checks the machinery with a bound loose enough for a
// monocular tracker (a wrong heading or a lost person is far above it).
#include "duet/track/body_tracker.hpp"

#include <gtest/gtest.h>

#include "duet/io/body_model.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/io/motion_file.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/vision/camera_rig.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

struct SyntheticScene {
  MotionClip clip;   // CMU joints, 30 fps
  MotionModel model; // body frame
  Camera camera;
};

SyntheticScene make_scene() {
  SyntheticScene scene;
  ReadOptions read;
  read.mm_per_unit = kCmuUnitMm;
  MotionClip a = read_motion(test::data_dir() / "cmu/18_01.bvh", read).clip;
  MotionClip b = read_motion(test::data_dir() / "cmu/19_01.bvh", read).clip;
  a = resample(slice_frames(a, 1), 30.0);  // frame 0 is the added T-pose
  b = resample(slice_frames(b, 1), 30.0);
  MotionModelOptions options;
  options.frame = PoseFrame::Body;
  options.hmm.states = 8;
  options.hmm.baum_welch.max_iterations = 20;
  scene.model = train_motion_model({a, b}, options);
  scene.clip = a;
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
  for (Eigen::Index p = 0; p < points; ++p) error += (pose.segment<3>(3 * p) - rebuilt.segment<3>(3 * p)).norm();
  EXPECT_LT(error / static_cast<double>(points), 60.0);
}

TEST(BodyTracker, RejectsARoomFrameModel) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  SyntheticScene scene = make_scene();
  scene.model.frame = PoseFrame::Room;
  EXPECT_THROW(BodyTracker(scene.camera, scene.model, BodyTrackerOptions{}), ::duet::InvalidArgument);
}

}  // namespace
}  // namespace duet
