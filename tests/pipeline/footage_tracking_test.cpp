// track_footage over a folder of rendered silhouettes: the same poses as a TrackingSession fed
// the same frames by hand, a callback per frame in order, outputs that begin at start_frame and
// stop at max_frames, a start frame past the end refused, and every bad option named.
#include "duet/pipeline/footage_tracking.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "duet/body/body_model.hpp"
#include "duet/io/error.hpp"
#include "duet/vision/camera_rig.hpp"
#include "rendered_walk.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

namespace fs = std::filesystem;

// The rendered walk's first 6 silhouettes as PNG files in a folder.
class TrackFootage : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(test::data_dir() / "cmu/18_01.bvh"))
      GTEST_SKIP() << "real data not found: " << test::data_dir() / "cmu/18_01.bvh";
    walk_ = test::rendered_walk(6);
    for (std::size_t f = 0; f < walk_.frames.size(); ++f)
      cv::imwrite((dir_ / fmt::format("{:04}.png", f)).string(), walk_.frames[f]);
  }
  test::TempDir dir_;
  test::RenderedWalk walk_;
};

FootageTrackingOptions silhouette_options(const fs::path& folder) {
  FootageTrackingOptions options;
  options.footage = folder;
  options.silhouettes = true;
  options.session.tracker.annealing.layers = 3;
  options.session.tracker.annealing.particles = 32;
  options.session.tracker.annealing.seed = 5;
  options.session.start = GroundStart{};
  options.session.follow_margin = 0.35;
  return options;
}

TEST_F(TrackFootage, IsATrackingSessionOverTheFrames) {
  FootageTrackingOptions options = silhouette_options(dir_.path());
  options.fps = 25.0;
  std::vector<long> done, expected;
  const FootageTrack track = track_footage(walk_.camera, walk_.model, options,
                                           [&](const SessionFrame& f, const FootageProgress& p) {
                                             EXPECT_EQ(f.frame + 1, p.frames_done);
                                             EXPECT_EQ(p.fps, 25.0);
                                             done.push_back(p.frames_done);
                                             expected.push_back(p.frames_expected);
                                           });
  EXPECT_EQ(done, (std::vector<long>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(expected, std::vector<long>(6, 6));
  ASSERT_EQ(track.points.frames(), 6);
  ASSERT_EQ(track.vertices.frames(), 6);
  EXPECT_EQ(track.points.point_names, walk_.model.points);
  EXPECT_EQ(track.vertices.points(), kBodyVertexCount);
  EXPECT_EQ(track.points.fps, 25.0);
  EXPECT_EQ(track.evaluations, 6 * 3 * 32);
  EXPECT_FALSE(track.automatic_start.has_value());

  // By hand: the same frames into a session of the same options give the same poses, bit for
  // bit (silhouette frames: edges from the silhouette).
  TrackingSessionOptions session_options = options.session;
  session_options.fps = 25.0;
  session_options.edges_from_frame = false;
  TrackingSession session(walk_.camera, walk_.model, nullptr, session_options);
  for (std::size_t f = 0; f < walk_.frames.size(); ++f) {
    const std::vector<SessionFrame> out = session.push(walk_.frames[f]);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].tracked.pose_mm.transpose(),
              track.points.positions_mm.row(static_cast<Eigen::Index>(f)));
  }
}

TEST_F(TrackFootage, StartFrameAndMaxFramesCutTheOutputs) {
  FootageTrackingOptions options = silhouette_options(dir_.path());
  options.start_frame = 2;
  options.max_frames = 3;
  long last_expected = 0;
  const FootageTrack track = track_footage(
      walk_.camera, walk_.model, options,
      [&](const SessionFrame&, const FootageProgress& p) { last_expected = p.frames_expected; });
  EXPECT_EQ(track.points.frames(), 3);
  EXPECT_EQ(last_expected, 3);
  // From frame 2 on: the same as footage whose first frame is frame 2.
  test::TempDir later;
  for (int f = 2; f < 5; ++f)
    cv::imwrite((later / fmt::format("{:04}.png", f)).string(),
                walk_.frames[static_cast<std::size_t>(f)]);
  FootageTrackingOptions from_two = silhouette_options(later.path());
  const FootageTrack again = track_footage(walk_.camera, walk_.model, from_two);
  EXPECT_EQ(again.points.positions_mm, track.points.positions_mm);

  options.start_frame = 6;
  try {
    track_footage(walk_.camera, walk_.model, options);
    FAIL() << "a start frame past the end was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("start_frame 6 is past the end"));
  }
  options.start_frame = 0;
  const Camera wide = look_at_camera(640, 480, 300.0, Eigen::Vector3d(0.0, 1500.0, 4000.0),
                                     Eigen::Vector3d(0.0, 900.0, 0.0));
  EXPECT_THROW(track_footage(wide, walk_.model, options), DimensionError);
}

TEST(FootageTrackingOptions, ValidateReportsEveryBadField) {
  FootageTrackingOptions o;
  o.footage = "video.avi";
  EXPECT_TRUE(o.problems().empty());
  o.background_model.method = "magic";
  o.background_model.median_frames = 2;
  o.fps = 0.0;
  o.start_frame = -2;
  o.max_frames = -1;
  o.session.follow_margin = -1.0;
  o.session.fps = 0.0;  // set from the footage: not checked
  using ::testing::StartsWith;
  const std::vector<std::string> problems = o.problems();
  EXPECT_THAT(
      problems,
      ::testing::ElementsAre(
          StartsWith("background_model: method must be horprasert or mog2, got 'magic'"),
          StartsWith("background_model: median_frames must be ≥ 3, got 2"),
          StartsWith("fps must be positive, got 0"), StartsWith("start_frame must be ≥ 0, got -2"),
          StartsWith("max_frames must be ≥ 0, got -1"),
          StartsWith("session: follow_margin must be in [0, 10]")));
  try {
    o.validate();
    FAIL() << "validate() accepted bad options";
  } catch (const InvalidArgument& e) {
    for (const std::string& p : problems) EXPECT_THAT(e.what(), ::testing::HasSubstr(p));
  }
  FootageTrackingOptions none;
  EXPECT_THAT(none.problems(), ::testing::ElementsAre(StartsWith("footage must name")));
  none.footage = "frames";
  none.silhouettes = true;
  none.background_model.method = "ignored for silhouettes";
  EXPECT_TRUE(none.problems().empty());
}

}  // namespace
}  // namespace duet
