// The tracker's foot term: Huber's ρ on how far, along the floor in the viewing direction, the
// floor point under the body's lowest image point lies from the floor point under the
// silhouette's foot pixel. References worked out by hand: ρ's values, the millimetres one pixel
// of the foot row spans on the floor for the test camera, and a body moved a known distance
// away from the camera along its line of sight.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "cmu_walk.hpp"
#include "duet/body/body_model.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/track/automatic_start.hpp"
#include "duet/track/body_tracker.hpp"
#include "duet/track/tracking_evaluation.hpp"
#include "duet/vision/camera_rig.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

// δ = 100 mm, cap 500 mm: u = |Δ| / δ; u² up to 1, then 2u − 1; held at u = 5 beyond the cap.
TEST(FootTerm, PenaltyIsHuberCappedAtTheCap) {
  EXPECT_DOUBLE_EQ(foot_penalty(0.0, 100.0, 500.0), 0.0);
  EXPECT_DOUBLE_EQ(foot_penalty(50.0, 100.0, 500.0), 0.25);
  EXPECT_DOUBLE_EQ(foot_penalty(-50.0, 100.0, 500.0), 0.25);
  EXPECT_DOUBLE_EQ(foot_penalty(100.0, 100.0, 500.0), 1.0);
  EXPECT_DOUBLE_EQ(foot_penalty(300.0, 100.0, 500.0), 5.0);
  EXPECT_DOUBLE_EQ(foot_penalty(500.0, 100.0, 500.0), 9.0);
  EXPECT_DOUBLE_EQ(foot_penalty(-2000.0, 100.0, 500.0), 9.0);
}

TEST(FootTerm, OptionsAreValidated) {
  BodyTrackerOptions options;
  options.foot_weight = -1.0;
  options.foot_scale_mm = 0.0;
  try {
    options.validate();
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("foot weight"), std::string::npos) << what;
    EXPECT_NE(what.find("foot scale"), std::string::npos) << what;
  }
  options = BodyTrackerOptions{};
  options.foot_cap_mm = 50.0;  // below the scale
  EXPECT_THROW(options.validate(), InvalidArgument);
}

// The foot pixel is kept only where it can be trusted: a person cut off by the image's bottom
// edge, or a second large blob, leaves it out.
TEST(FootTerm, ObservationKeepsOnlyAReliableFootPixel) {
  cv::Mat mask = cv::Mat::zeros(240, 320, CV_8U);
  mask(cv::Rect(150, 60, 20, 120)).setTo(255);  // rows 60..179
  const TrackingObservation one = make_observation(cv::Mat(), mask);
  ASSERT_TRUE(one.foot_px.has_value());
  // The bottom edge of row 179; the median column of the lowest rows (150..169) is 160. The
  // 5 × 5 median leaves a rectangle's straight bottom edge where it is.
  EXPECT_DOUBLE_EQ(one.foot_px->y(), 179.5);
  EXPECT_DOUBLE_EQ(one.foot_px->x(), 160.0);

  cv::Mat cut = cv::Mat::zeros(240, 320, CV_8U);
  cut(cv::Rect(150, 140, 20, 100)).setTo(255);  // down to the last row
  EXPECT_FALSE(make_observation(cv::Mat(), cut).foot_px.has_value());

  cv::Mat two = mask.clone();
  two(cv::Rect(40, 100, 20, 40)).setTo(255);  // a third of the person's area, apart
  EXPECT_FALSE(make_observation(cv::Mat(), two).foot_px.has_value());

  ObservationOptions off;
  off.locate_foot = false;
  EXPECT_FALSE(make_observation(cv::Mat(), mask, off).foot_px.has_value());

  // Cut to a region whose bottom edge is the person's lowest row (180, exclusive): the person
  // may go on below it, so the foot is not trusted; a region reaching lower trusts it.
  ObservationOptions cut_at_feet;
  cut_at_feet.region = cv::Rect(100, 40, 120, 140);  // rows 40..179
  EXPECT_FALSE(make_observation(cv::Mat(), mask, cut_at_feet).foot_px.has_value());
  ObservationOptions below_feet;
  below_feet.region = cv::Rect(100, 40, 120, 160);  // rows 40..199
  EXPECT_TRUE(make_observation(cv::Mat(), mask, below_feet).foot_px.has_value());
  ObservationOptions cut_at_side;
  cut_at_side.region = cv::Rect(150, 40, 100, 160);  // the person's left column is its edge
  EXPECT_FALSE(make_observation(cv::Mat(), mask, cut_at_side).foot_px.has_value());
}

// The tracker's own body rendered exactly (ray cast) at state s, 640 × 480, f = 600 px, the
// camera 2.5 m up and 5 m away horizontally. At s the body's lowest outline point is the
// silhouette's foot up to the foot row's quantisation (half a pixel) and the outline's
// approximation (ProjectedCone, another half at most): one pixel of the foot row spans
// (D² + H²) / (f · H) = (5000² + 2500²) / (600 · 2500) ≈ 21 mm of floor. Moved 300 mm straight
// away from the camera, the offset grows by 300 · H / (H − y), y the height of the point the
// lowest ray grazes (within ±60 mm of the floor for a standing foot): 293..307 mm.
TEST(FootTerm, ABodyMovedAwayAlongTheViewIsOffByTheDistanceMoved) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  test::CmuWalk walk = test::cmu_walk_and_model();
  const Eigen::Vector3d root = walk.clip.point(0, walk.clip.index_of("Hips"));
  const Eigen::Vector3d eye = root + Eigen::Vector3d(3000.0, 2500.0 - root.y(), 4000.0);
  const Camera camera =
      look_at_camera(640, 480, 600.0, eye, Eigen::Vector3d(root.x(), 900.0, root.z()));
  BodyTrackerOptions off;
  off.foot_weight = 0.0;
  BodyTrackerOptions on = off;
  on.foot_weight = 1.0;
  on.foot_scale_mm = 100.0;
  on.foot_cap_mm = 500.0;
  const BodyTracker plain(camera, walk.model, off);
  const BodyTracker footed(camera, walk.model, on);
  const BodyState s = plain.state_from_pose(walk.clip.positions_mm.row(0).transpose());
  const RenderedBody rendered = BodyRenderer(camera).shade(
      body_cones(plain.world_vertices(s), off.body_size), ShadingOptions{});
  const TrackingObservation observation = make_observation(rendered.colour, rendered.mask);
  ASSERT_TRUE(observation.foot_px.has_value());

  const std::optional<double> at_s = footed.foot_offset_mm(s, observation);
  ASSERT_TRUE(at_s.has_value());
  EXPECT_LE(std::abs(*at_s), 21.0);

  // Straight away from the camera through the silhouette's floor point (silhouette_foot, the
  // automatic start's reading of the same pixel).
  const auto foot = silhouette_foot(camera, rendered.mask);
  ASSERT_TRUE(foot.has_value());
  Eigen::Vector2d away(foot->ground_mm.x() - eye.x(), foot->ground_mm.z() - eye.z());
  away.normalize();
  BodyState moved = s;
  moved.x_mm += 300.0 * away.x();
  moved.z_mm += 300.0 * away.y();
  const std::optional<double> at_moved = footed.foot_offset_mm(moved, observation);
  ASSERT_TRUE(at_moved.has_value());
  RecordProperty("offsets_mm", fmt::format("at s {:.1f}, moved {:.1f}", *at_s, *at_moved));
  EXPECT_NEAR(*at_moved - *at_s, 300.0, 7.5);
  EXPECT_NEAR(*at_moved, 300.0, 7.5 + 21.0);
  // The energy grows by weight · ρ(Δ): for Δ = 300 mm, 1 · (2 · 3 − 1) = 5 (±0.6 from Δ's
  // ±28.5 mm at ρ's slope 2 / δ).
  const double added = footed.energy(moved, observation) - plain.energy(moved, observation);
  EXPECT_NEAR(added, foot_penalty(*at_moved, 100.0, 500.0), 1e-9);
  EXPECT_NEAR(added, 5.0, 0.6);
  // Towards the camera the offset is negative and costs the same for the same distance.
  BodyState nearer = s;
  nearer.x_mm -= 300.0 * away.x();
  nearer.z_mm -= 300.0 * away.y();
  EXPECT_NEAR(*footed.foot_offset_mm(nearer, observation) - *at_s, -300.0, 7.5);
  // Sideways (across the view) the floor point moves along the foot's image row: no depth.
  BodyState aside = s;
  aside.x_mm += 300.0 * away.y();
  aside.z_mm -= 300.0 * away.x();
  EXPECT_NEAR(*footed.foot_offset_mm(aside, observation), *at_s, 21.0);
  // No foot pixel, no term.
  TrackingObservation footless = observation;
  footless.foot_px.reset();
  EXPECT_FALSE(footed.foot_offset_mm(moved, footless).has_value());
  EXPECT_NEAR(footed.energy(moved, footless), plain.energy(moved, footless), 1e-12);
}

// No bias from the observation: the tracker's own body rendered exactly at its own state, seen
// side-on from 1.0 m high at 5 m through 320 × 240 pixels (one foot-row pixel ≈ (5000² + 1000²) /
// (300 · 1000) ≈ 87 mm of floor), every second frame of 18_01's first 60. The quantisation of
// the foot row averages out (the outline's bottom is uniform within the last row), so the mean
// Δ must stay within a quarter pixel (22 mm) of 0. A foot pixel read off the 5 × 5 median alone
// was half a pixel (43 mm) short: the median wears the lowest rows off a small foot.
TEST(FootTerm, FootPixelIsUnbiasedOnSmallFeet) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  test::CmuWalk walk = test::cmu_walk_and_model();
  EvaluationView side;
  side.azimuth_deg = 90.0;
  side.distance_mm = 5000.0;
  side.height_mm = 1000.0;
  const Camera camera = evaluation_camera(walk.clip, side);
  const BodyTracker tracker(camera, walk.model, BodyTrackerOptions{});
  const BodyRenderer renderer(camera);
  double total = 0.0;
  int frames = 0;
  for (Eigen::Index f = 0; f < 60; f += 2) {
    const BodyState s = tracker.state_from_pose(walk.clip.positions_mm.row(f).transpose());
    const RenderedBody rendered = renderer.shade(
        body_cones(tracker.world_vertices(s), tracker.options().body_size), ShadingOptions{});
    const std::optional<double> offset =
        tracker.foot_offset_mm(s, make_observation(rendered.colour, rendered.mask));
    ASSERT_TRUE(offset.has_value()) << "frame " << f;
    total += *offset;
    ++frames;
  }
  EXPECT_LT(std::abs(total / frames), 22.0) << "mean offset " << total / frames << " mm";
}

// A body 1.95 m tall (the model's stands about 1.7 m) walking across a near-horizontal side view
// (the camera 1.0 m high, 5 m away), tracked with the default options: the size is in the state
// and, from one camera, a larger body farther away and a smaller one nearer draw nearly the same
// outline; only where the feet meet the floor tells them apart. The pelvis's depth error (camera
// z), averaged over the frames and 4 seeds, must drop with the foot term on by a fifth at least
// (measured: 214 mm without, 126 mm with the default weight).
TEST(FootTerm, LowersTheDepthErrorOnASideViewOfATallerBody) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  test::CmuWalk walk = test::cmu_walk_and_model();
  const MotionClip clip = slice_frames(walk.clip, 0, 30);
  EvaluationView side;
  side.azimuth_deg = 90.0;
  side.distance_mm = 5000.0;
  side.height_mm = 1000.0;
  const Camera camera = evaluation_camera(clip, side);
  SyntheticTrackingOptions synthetic;
  synthetic.body.stature_mm = 1950.0;
  const auto depth_error = [&](double foot_weight) {
    double total = 0.0;
    long frames = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      BodyTrackerOptions o;
      o.annealing.layers = 6;
      o.annealing.particles = 128;
      o.annealing.seed = seed;
      o.foot_weight = foot_weight;
      const TrackingEvaluation e = evaluate_tracking(clip, camera, walk.model, o, synthetic);
      const auto& names = e.truth_vertices.point_names;
      const Eigen::Index pelvis = std::find(names.begin(), names.end(), "pelvis") - names.begin();
      for (Eigen::Index f = 0; f < e.truth_vertices.frames(); ++f, ++frames) {
        total += std::abs(camera.depth(e.estimated_vertices.point(f, pelvis)) -
                          camera.depth(e.truth_vertices.point(f, pelvis)));
      }
    }
    return total / static_cast<double>(frames);
  };
  const double without = depth_error(0.0);
  const double with = depth_error(BodyTrackerOptions::kCleanSilhouetteFootWeight);
  RecordProperty("depth_error_mm", fmt::format("{:.0f} without, {:.0f} with", without, with));
  EXPECT_LT(with, 0.8 * without) << "pelvis depth error " << without << " mm without the term, "
                                 << with << " mm with it";
}

}  // namespace
}  // namespace duet
