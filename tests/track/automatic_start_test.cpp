// Starting a track with no known pose: the silhouette's foot point and stature against geometry
// worked by hand (a thin upright cylinder seen by a known camera), and the whole start on
// rendered frames of a real CMU walk against the true first pose.
#include "duet/track/automatic_start.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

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

// 640 × 480, f = 600 px, 1.5 m high, 4.24 m from the origin, looking at (0, 0.9 m, 0).
Camera test_camera() {
  return look_at_camera(640, 480, 600.0, Eigen::Vector3d(3000.0, 1500.0, -3000.0),
                        Eigen::Vector3d(0.0, 900.0, 0.0));
}

cv::Mat pole_mask(const Camera& camera, const Eigen::Vector3d& base, double height_mm,
                  double radius_mm) {
  TruncatedCone pole;
  pole.a_mm = base;
  pole.b_mm = base + Eigen::Vector3d(0.0, height_mm, 0.0);
  pole.radius_a_mm = radius_mm;
  pole.radius_b_mm = radius_mm;
  const std::vector<TruncatedCone> cones{pole};
  return BodyRenderer(camera).silhouette(cones);
}

// A pole of radius r stands on the floor at (x, z). The blob's lowest pixels are the base disc's
// edge nearest the camera, so the foot lies r from the axis towards the camera (horizontally).
// Its top: the camera (1.5 m) is below the pole's top (1.8 m), so the highest image point of the
// top disc is its near edge, which stands straight above that same foot point: the stature seen
// is the pole's height.
TEST(SilhouetteFoot, FindsTheNearEdgeOfAPolesBaseAndItsHeight) {
  const Camera camera = test_camera();
  const Eigen::Vector3d centre = camera.centre_world();
  for (const Eigen::Vector3d& base :
       {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(-600.0, 0.0, 400.0),
        Eigen::Vector3d(500.0, 0.0, 900.0)}) {
    const double radius = 20.0;
    const cv::Mat mask = pole_mask(camera, base, 1800.0, radius);
    const auto foot = silhouette_foot(camera, mask);
    ASSERT_TRUE(foot.has_value());
    Eigen::Vector3d towards(centre.x() - base.x(), 0.0, centre.z() - base.z());
    const Eigen::Vector3d expected = base + radius * towards.normalized();
    // One image row near the floor at 4–5 m spans about 25 mm of floor along the view (the ray
    // meets it at ≈ 19° here); half a row of rounding in each of foot and pixel edge: 40 mm.
    EXPECT_NEAR(foot->ground_mm.x(), expected.x(), 40.0) << base.transpose();
    EXPECT_NEAR(foot->ground_mm.z(), expected.z(), 40.0) << base.transpose();
    EXPECT_NEAR(foot->ground_mm.y(), 0.0, 1e-6);
    // One row at the pole's top is ≈ 8 mm of height at this distance: 20 mm.
    EXPECT_NEAR(foot->top_height_mm, 1800.0, 20.0) << base.transpose();
  }
}

TEST(SilhouetteFoot, AnEmptyMaskHasNoFoot) {
  const Camera camera = test_camera();
  EXPECT_FALSE(silhouette_foot(camera, cv::Mat::zeros(480, 640, CV_8U)).has_value());
  EXPECT_FALSE(silhouette_foot(camera, cv::Mat::zeros(480, 640, CV_32F)).has_value());
  // A blob wholly above the horizon: its rays never meet the floor.
  cv::Mat sky = cv::Mat::zeros(480, 640, CV_8U);
  sky(cv::Rect(300, 0, 20, 10)).setTo(255);
  EXPECT_FALSE(silhouette_foot(camera, sky).has_value());
}

// A silhouette broken at the waist (the upper body the larger piece) still stands on the legs'
// lowest row; a far-away speck of noise is not part of it.
TEST(SilhouetteFoot, JoinsTheBrokenPiecesOfOnePerson) {
  const Camera camera = test_camera();
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8U);
  mask(cv::Rect(300, 100, 40, 120)).setTo(255);  // head and trunk: 4800 px
  mask(cv::Rect(305, 223, 30, 100)).setTo(255);  // legs, 3 rows below: 3000 px
  mask(cv::Rect(600, 440, 3, 3)).setTo(255);     // noise
  const auto foot = silhouette_foot(camera, mask);
  ASSERT_TRUE(foot.has_value());
  EXPECT_EQ(foot->box, cv::Rect(300, 100, 40, 223));
  EXPECT_DOUBLE_EQ(foot->foot_px.y(), 322.5);  // the legs' last row is 322
  EXPECT_DOUBLE_EQ(foot->foot_px.x(), 320.0);  // median of columns 305..334
  EXPECT_EQ(foot->area_px, 4800 + 3000);
}

using WalkScene = test::CmuWalk;
WalkScene make_walk_scene() { return test::cmu_walk_and_model(); }

// 18_01 walks towards its partner for its first second: the start found from the rendered
// silhouettes alone lies near the true root on the floor and faces the way the person walks.
TEST(AutomaticStart, FindsAWalkersPositionAndHeadingFromTheFirstFrames) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const WalkScene scene = make_walk_scene();
  const Eigen::Vector3d root = scene.clip.point(0, scene.clip.index_of("Hips"));
  const Camera camera =
      look_at_camera(320, 240, 300.0, root + Eigen::Vector3d(2500.0, 1500.0 - root.y(), 3500.0),
                     Eigen::Vector3d(root.x(), 900.0, root.z()));
  BodyTracker tracker(camera, scene.model, BodyTrackerOptions{});
  const BodyRenderer renderer(camera);
  const auto mapping = *find_vertex_mapping(scene.clip.point_names);
  const MotionClip truth = body_vertices(scene.clip, mapping);
  std::vector<TrackingObservation> frames;
  for (int f = 0; f < 16; ++f) {
    const RenderedBody rendered = renderer.shade(
        body_cones(body_vertex_matrix(truth, f), default_body_size()), ShadingOptions{});
    frames.push_back(make_observation(rendered.colour, rendered.mask));
  }
  const AutomaticStart start = automatic_start(tracker, frames, 30.0);
  const BodyState expected = tracker.state_from_pose(scene.clip.positions_mm.row(0).transpose());
  EXPECT_TRUE(start.heading_from_motion) << "speed " << start.speed_mm_s << " mm/s";
  EXPECT_EQ(start.frames_used, 16);  // ⌈0.5 s · 30⌉ + 1
  // A stride is ≈ 700 mm and the foot point is the nearest foot's edge, not the root below the
  // pelvis: 300 mm is well inside a stride and far below the metres of a wrong blob.
  EXPECT_LT(std::hypot(start.state.x_mm - expected.x_mm, start.state.z_mm - expected.z_mm), 300.0);
  // The hips' line swings ±10–15° over a gait cycle; the walk's direction is steadier: 30°.
  EXPECT_LT(std::abs(std::remainder(start.state.heading_rad - expected.heading_rad,
                                    2.0 * std::numbers::pi)),
            30.0 * std::numbers::pi / 180.0);
  EXPECT_EQ(start.state.coefficients.size(), scene.model.eigenspace.dims());
  // Rendered with the model's own body, so the size is the model's: the silhouette's top is
  // within 2 rows (≈ 30 mm of 1.7 m at 4.3 m) of the head top, and the mean pose's head top
  // differs from a walking frame's by a few cm: 6 %.
  EXPECT_NEAR(start.state.scale, 1.0, 0.06);
}

// A person who stands still: the heading cannot come from motion, so it is the best of the
// headings by energy; the position is still the foot point's.
TEST(AutomaticStart, AStandingPersonGetsTheHeadingOfLowestEnergy) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const WalkScene scene = make_walk_scene();
  const Camera camera = test_camera();
  BodyTracker tracker(camera, scene.model, BodyTrackerOptions{});
  const cv::Mat mask = pole_mask(camera, Eigen::Vector3d(200.0, 0.0, -100.0), 1700.0, 150.0);
  const std::vector<TrackingObservation> frames(5, make_observation(cv::Mat(), mask));
  AutomaticStartOptions options;
  options.headings = 4;
  options.estimate_scale = false;  // every candidate at the model's size, as the loop below
  const AutomaticStart start = automatic_start(tracker, frames, 10.0, options);
  EXPECT_FALSE(start.heading_from_motion);
  EXPECT_NEAR(start.speed_mm_s, 0.0, 1e-9);
  // The foot is the pole's near edge, 150 mm towards the camera, ± a row (40 mm).
  EXPECT_LT(std::hypot(start.state.x_mm - 200.0, start.state.z_mm + 100.0), 150.0 + 40.0);
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) {
    BodyState s = start.state;
    s.heading_rad = std::remainder(k * std::numbers::pi / 2.0, 2.0 * std::numbers::pi);
    for (Eigen::Index j = 0; j < scene.model.hmm.emission().states(); ++j) {
      s.coefficients = scene.model.hmm.emission().state(j).mean();
      best = std::min(best, tracker.energy(s, frames.front()));
    }
  }
  EXPECT_DOUBLE_EQ(tracker.energy(start.state, frames.front()), best);
}

TEST(AutomaticStart, BadOptionsAndNoSilhouetteAreNamedErrors) {
  AutomaticStartOptions bad;
  bad.window_s = -1.0;
  bad.min_speed_mm_s = std::nan("");
  bad.headings = 0;
  try {
    bad.validate();
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("window"), std::string::npos) << what;
    EXPECT_NE(what.find("speed"), std::string::npos) << what;
    EXPECT_NE(what.find("headings"), std::string::npos) << what;
  }
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const WalkScene scene = make_walk_scene();
  BodyTracker tracker(test_camera(), scene.model, BodyTrackerOptions{});
  const std::vector<TrackingObservation> empty(
      3, make_observation(cv::Mat(), cv::Mat::zeros(480, 640, CV_8U)));
  EXPECT_THROW(automatic_start(tracker, empty, 30.0), NumericalError);
  EXPECT_THROW(automatic_start(tracker, {}, 30.0), InvalidArgument);
}

}  // namespace
}  // namespace duet
