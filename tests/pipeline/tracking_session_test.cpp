// TrackingSession on silhouettes of real CMU motion rendered through a known camera: frames are
// held until the automatic start has its window and then come out in order, the track stays
// near the truth, the region follows the person and drops another person's silhouette, a given
// start near a spot ignores what lies elsewhere, and bad options are all reported at once.
#include "duet/pipeline/tracking_session.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "duet/io/error.hpp"
#include "rendered_walk.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

using Scene = test::RenderedWalk;

Scene make_scene(int frames, const cv::Rect& distractor = {}) {
  return test::rendered_walk(frames, distractor);
}

double mean_vertex_error_mm(const BodyVertexMatrix& estimate, const BodyVertexMatrix& truth) {
  double sum = 0.0;
  for (int v = 0; v < kBodyVertexCount; ++v) sum += (estimate.col(v) - truth.col(v)).norm();
  return sum / kBodyVertexCount;
}

TrackingSessionOptions small_filter(int layers, int particles) {
  TrackingSessionOptions options;
  options.tracker.annealing.layers = layers;
  options.tracker.annealing.particles = particles;
  options.tracker.annealing.seed = 2;
  options.edges_from_frame = false;
  return options;
}

// The automatic start's window at 30 frames/s is ⌈0.5 · 30⌉ + 1 = 16 frames: the first 15 pushes
// give nothing, the 16th all 16 frames, every later push its own frame.
TEST(TrackingSession, HoldsTheStartWindowThenTracksNearTheTruth) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const int frames = 18;
  const Scene scene = make_scene(frames);
  TrackingSession session(scene.camera, scene.model, nullptr, small_filter(6, 128));
  std::vector<SessionFrame> tracked;
  for (int f = 0; f < frames; ++f) {
    std::vector<SessionFrame> out = session.push(scene.frames[static_cast<std::size_t>(f)]);
    const std::size_t expected = f < 15 ? 0 : f == 15 ? 16 : 1;
    ASSERT_EQ(out.size(), expected) << "push " << f;
    EXPECT_EQ(session.started(), f >= 15);
    for (auto& s : out) tracked.push_back(std::move(s));
  }
  EXPECT_TRUE(session.finish().empty());
  ASSERT_EQ(tracked.size(), static_cast<std::size_t>(frames));
  ASSERT_TRUE(session.automatic_start().has_value());
  EXPECT_TRUE(session.automatic_start()->heading_from_motion);
  double total = 0.0;
  for (int f = 0; f < frames; ++f) {
    const SessionFrame& s = tracked[static_cast<std::size_t>(f)];
    EXPECT_EQ(s.frame, f);
    EXPECT_EQ(s.tracked.report.evaluations, 6 * 128);
    EXPECT_FALSE(s.image.empty());
    total += mean_vertex_error_mm(s.tracked.vertices_mm, body_vertex_matrix(scene.truth, f));
  }
  // 200 mm, as the CLI's automatic-start test: a start found in the image (the foot point is a
  // foot's edge, not the root); a body turned round or a lost track is far above it.
  EXPECT_LT(total / frames, 200.0);
}

// Footage shorter than the start window: finish() starts from what it holds.
TEST(TrackingSession, FinishStartsFromTheFramesHeld) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const Scene scene = make_scene(5);
  TrackingSession session(scene.camera, scene.model, nullptr, small_filter(2, 16));
  for (const cv::Mat& frame : scene.frames) EXPECT_TRUE(session.push(frame).empty());
  EXPECT_FALSE(session.started());
  const std::vector<SessionFrame> out = session.finish();
  ASSERT_EQ(out.size(), 5u);
  for (std::size_t f = 0; f < out.size(); ++f) EXPECT_EQ(out[f].frame, static_cast<long>(f));
  EXPECT_TRUE(session.started());
  EXPECT_TRUE(session.finish().empty());
}

int pixels_in(const cv::Mat& mask, const cv::Rect& box) { return cv::countNonZero(mask(box)); }

// Another, smaller person's blob at the image's left edge, far from the walker (the start takes
// the largest blob). Until the start the
// region is the whole image (the held frames see the blob); from the start on it follows the
// walker: the blob is cut away and the walker's true silhouette stays inside.
TEST(TrackingSession, RegionFollowsThePersonAndDropsAnother) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const cv::Rect other(4, 150, 12, 40);
  const int frames = 10;
  const Scene scene = make_scene(frames, other);
  TrackingSessionOptions options = small_filter(4, 64);
  options.automatic_start.window_s = 0.1;  // ⌈3⌉ + 1 = 4 frames held
  options.follow_margin = 0.35;
  TrackingSession session(scene.camera, scene.model, nullptr, options);
  std::vector<SessionFrame> tracked;
  for (const cv::Mat& frame : scene.frames)
    for (auto& s : session.push(frame)) tracked.push_back(std::move(s));
  ASSERT_EQ(tracked.size(), static_cast<std::size_t>(frames));
  const cv::Rect image(0, 0, 320, 240);
  for (std::size_t f = 0; f < tracked.size(); ++f) {
    const SessionFrame& s = tracked[f];
    if (f < 4) {  // held: cut with the first region, the whole image
      EXPECT_EQ(s.region.area(), 0) << f;
      EXPECT_EQ(pixels_in(s.mask, other), other.area()) << f;
    } else {
      EXPECT_EQ(s.region, tracked[f - 1].next_region) << f;
      EXPECT_GT(s.region.area(), 0) << f;
      EXPECT_LT(s.region.area(), image.area() / 3) << f;
      EXPECT_EQ(pixels_in(s.mask, other), 0) << f;
      // Nearly all of the walker's true silhouette lies inside the region it was looked for in.
      const cv::Mat& truth = scene.frames[f];
      const cv::Rect box = scene.boxes[f];
      EXPECT_GT(pixels_in(truth, box & s.region), 0.9 * pixels_in(truth, box))
          << f << ": region " << s.region << ", the person's box " << box << ", error "
          << mean_vertex_error_mm(s.tracked.vertices_mm,
                                  body_vertex_matrix(scene.truth, static_cast<Eigen::Index>(f)));
    }
    // Held frames but the last keep the first region for the next frame too.
    EXPECT_EQ(s.next_region.area() > 0, f >= 3) << f;
  }
}

// A fixed region: nothing outside it reaches the tracker; one outside the image is refused.
TEST(TrackingSession, FixedRegionKeepsTheSilhouetteInside) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const cv::Rect other(4, 150, 12, 40);
  const Scene scene = make_scene(2, other);
  TrackingSessionOptions options = small_filter(2, 16);
  options.region = cv::Rect(60, -20, 240, 300);  // clipped to 60,0 240×240
  options.start = GroundStart{};
  TrackingSession session(scene.camera, scene.model, nullptr, options);
  for (const cv::Mat& frame : scene.frames) {
    const std::vector<SessionFrame> out = session.push(frame);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].region, cv::Rect(60, 0, 240, 240));
    EXPECT_EQ(out[0].next_region, out[0].region);
    EXPECT_EQ(pixels_in(out[0].mask, other), 0);
    EXPECT_EQ(cv::countNonZero(out[0].mask), cv::countNonZero(frame(out[0].region)));
  }
  options.region = cv::Rect(400, 10, 20, 20);
  EXPECT_THROW(TrackingSession(scene.camera, scene.model, nullptr, options), InvalidArgument);
}

// A start given near a spot: the start's silhouette is looked for around the spot and the
// first frame's region is the start pose's outline, so another person elsewhere is never seen;
// the start's ground position is the one given.
TEST(TrackingSession, GivenStartNearASpotIgnoresOtherPeople) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const cv::Rect other(4, 150, 12, 40);
  const Scene scene = make_scene(3, other);
  TrackingSessionOptions options = small_filter(3, 32);
  options.follow_margin = 0.35;
  // The pelvis's ground point, facing +Z (the region only needs the spot).
  options.start = GroundStart{scene.root_mm.x(), scene.root_mm.z(), 0.0, true};
  TrackingSession session(scene.camera, scene.model, nullptr, options);
  for (const cv::Mat& frame : scene.frames) {
    const std::vector<SessionFrame> out = session.push(frame);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_GT(out[0].region.area(), 0);
    EXPECT_EQ(pixels_in(out[0].mask, other), 0) << out[0].frame;
    EXPECT_GT(cv::countNonZero(out[0].mask), 0);
  }
  EXPECT_FALSE(session.automatic_start().has_value());
  // Without a silhouette near the spot there is nothing to start from.
  TrackingSessionOptions far = options;
  far.start = GroundStart{scene.root_mm.x() + 8000.0, scene.root_mm.z() - 8000.0, 0.0, true};
  TrackingSession lost(scene.camera, scene.model, nullptr, far);
  EXPECT_THROW(lost.push(cv::Mat::zeros(240, 320, CV_8U)), NumericalError);
}

TEST(TrackingSession, FramesOfAnotherSizeAreRefused) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const Scene scene = make_scene(1);
  TrackingSession session(scene.camera, scene.model, nullptr, small_filter(2, 16));
  EXPECT_THROW(session.push(cv::Mat::zeros(120, 160, CV_8U)), DimensionError);
}

TEST(TrackingSessionOptions, DefaultsAreValid) {
  EXPECT_TRUE(TrackingSessionOptions{}.problems().empty());
  EXPECT_NO_THROW(TrackingSessionOptions{}.validate());
}

// Every bad field is its own problem, named, and validate() lists them all in one error.
TEST(TrackingSessionOptions, ValidateReportsEveryBadField) {
  TrackingSessionOptions o;
  o.tracker.edge_weight = -1.0;
  o.automatic_start.headings = 0;
  o.fps = 0.0;
  o.region = cv::Rect(0, 0, -5, 10);
  o.follow_margin = 11.0;
  o.observation.coverage_samples = -1;
  o.observation.edge_blur_sigma_px = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::string> problems = o.problems();
  using ::testing::HasSubstr;
  using ::testing::StartsWith;
  EXPECT_THAT(problems, ::testing::ElementsAre(
                            AllOf(StartsWith("tracker: "), HasSubstr("edge weight")),
                            AllOf(StartsWith("automatic_start: "), HasSubstr("headings")),
                            StartsWith("fps must be positive, got 0"),
                            StartsWith("region must not have a negative size, got -5×10"),
                            StartsWith("follow_margin must be in [0, 10], got 11"),
                            AllOf(StartsWith("observation: blur"), HasSubstr("nan")),
                            StartsWith("observation: coverage samples must be ≥ 0, got -1")));
  try {
    o.validate();
    FAIL() << "validate() accepted bad options";
  } catch (const InvalidArgument& e) {
    for (const std::string& p : problems) EXPECT_THAT(e.what(), HasSubstr(p));
  }
  // A given start replaces the automatic one: its options are not checked, its numbers are.
  TrackingSessionOptions given;
  given.automatic_start.headings = 0;
  given.start = GroundStart{0.0, std::numeric_limits<double>::infinity(), 0.0, false};
  EXPECT_THAT(given.problems(), ::testing::ElementsAre(StartsWith("start must be finite")));
}

}  // namespace
}  // namespace duet
