// The live loop in process on rendered silhouettes of a CMU walk with a small response model
// (A: 18_01; B: the same walk 0.8 m to A's side, in view of the camera): every frame comes out
// once, in order, as soon as its B is decided — the windowed decoder's look-ahead and the automatic
// start's held frames delay it, finish() hands out the rest — and B is drawn into the composite;
// bad options and a tracking model without the response model's A points are refused.
#include "duet/pipeline/live_loop.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <opencv2/imgproc.hpp>

#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "rendered_walk.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

struct LiveScene {
  MotionModel track_model;
  DualHmm dual;
  Camera camera;
  std::vector<cv::Mat> frames;  // A's silhouettes as BGR frames
};

LiveScene make_live_scene(int frames) {
  LiveScene scene;
  test::RenderedWalk walk = test::rendered_walk(frames);
  scene.track_model = std::move(walk.model);
  scene.camera = walk.camera;
  SceneTransform beside;
  beside.translation_mm = Eigen::Vector3d(800.0, 0.0, 0.0);
  const Eigen::Index n = std::min<Eigen::Index>(90, walk.clip.frames());
  DualHmmOptions dual_options;
  dual_options.hmm.states = 3;
  dual_options.hmm.baum_welch.max_iterations = 5;
  scene.dual = DualHmm::train({TrainingPair{slice_frames(walk.clip, 0, n),
                                            slice_frames(transformed(walk.clip, beside), 0, n)}},
                              dual_options);
  for (const cv::Mat& mask : walk.frames) {
    cv::Mat bgr;
    cv::cvtColor(mask, bgr, cv::COLOR_GRAY2BGR);
    scene.frames.push_back(bgr);
  }
  return scene;
}

LiveLoopOptions small_loop(int window) {
  LiveLoopOptions options;
  options.tracking.tracker.annealing.layers = 2;
  options.tracking.tracker.annealing.particles = 16;
  options.tracking.edges_from_frame = false;
  options.tracking.automatic_start.window_s = 0.1;  // 4 frames held for the start
  options.response.decoder.kind = DecoderKind::Windowed;
  options.response.decoder.window = window;  // B's frame k decided window − 2 frames later
  return options;
}

// Window 5: B's frame k is decided from A's frames up to k + 3 at the earliest, and the first 4
// frames are held for A's start; so nothing comes out of the first 3 pushes, no frame k before
// A's frame k + 3 was pushed, every frame once and in order, and finish() hands out at least the
// last 3.
TEST(LiveLoop, FramesComeOutOnceInOrderAsSoonAsBIsDecided) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const int frames = 12;
  const LiveScene scene = make_live_scene(frames);
  LiveLoop loop(scene.camera, scene.track_model, nullptr, scene.dual, small_loop(5));
  std::vector<LiveFrame> done;
  for (int f = 0; f < frames; ++f) {
    std::vector<LiveFrame> out = loop.push(scene.frames[static_cast<std::size_t>(f)]);
    if (f < 3) {
      EXPECT_TRUE(out.empty()) << "push " << f;
    }
    for (auto& d : out) {
      EXPECT_EQ(d.frame, static_cast<long>(done.size()));
      EXPECT_LE(d.frame + 3, f) << "B's frame " << d.frame << " came out at push " << f;
      EXPECT_GE(d.latency_frames, 3);
      done.push_back(std::move(d));
    }
  }
  EXPECT_GT(done.size(), 0u) << "nothing came out before finish()";
  std::vector<LiveFrame> rest = loop.finish();
  EXPECT_GE(rest.size(), 3u);
  for (auto& d : rest) {
    EXPECT_EQ(d.frame, static_cast<long>(done.size()));
    done.push_back(std::move(d));
  }
  ASSERT_EQ(done.size(), static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    const LiveFrame& d = done[static_cast<std::size_t>(f)];
    EXPECT_EQ(d.composite.size(), cv::Size(320, 240));
    EXPECT_EQ(d.b_pose_mm.size(),
              3 * static_cast<Eigen::Index>(scene.dual.parts().point_names_b.size()));
    EXPECT_EQ(d.a_pose_mm.size(), 3 * static_cast<Eigen::Index>(scene.track_model.points.size()));
    EXPECT_GT(d.roi.area(), 0);
    // B, drawn 0.8 m beside A, changes a body's worth of pixels of A's frame.
    cv::Mat diff;
    cv::absdiff(d.composite, scene.frames[static_cast<std::size_t>(f)], diff);
    EXPECT_GT(cv::countNonZero(diff.reshape(1)), 300) << f;
  }
}

TEST(LiveLoop, RefusesATrackingModelWithoutTheResponseModelsPoints) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const LiveScene scene = make_live_scene(1);
  DualHmmParts parts = scene.dual.parts();
  parts.point_names_a.back() = "NotAJoint";
  const DualHmm renamed(parts);
  try {
    LiveLoop loop(scene.camera, scene.track_model, nullptr, renamed, small_loop(5));
    FAIL() << "a response model whose A has a point the tracking model lacks was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("no point 'NotAJoint'"));
  }
}

TEST(LiveLoopOptions, ValidateReportsEveryBadField) {
  EXPECT_TRUE(LiveLoopOptions{}.problems().empty());
  EXPECT_EQ(LiveLoopOptions{}.tracking.follow_margin, 0.35);  // the live loop follows A
  LiveLoopOptions o;
  o.tracking.fps = -1.0;
  o.response.decoder.window = 1;
  o.compositor.shadow_opacity = 2.0;
  o.scene_from_model.translation_mm.x() = std::numeric_limits<double>::quiet_NaN();
  using ::testing::StartsWith;
  EXPECT_THAT(o.problems(),
              ::testing::ElementsAre(StartsWith("tracking: fps must be positive"),
                                     StartsWith("response: "), StartsWith("compositor: "),
                                     StartsWith("scene_from_model must be finite")));
  EXPECT_THROW(o.validate(), InvalidArgument);
}

}  // namespace
}  // namespace duet
