// Synthetic footage of a CMU trial: every frame handed over in order, equal to the renderer's own
// drawing of the body, the noise seeded, a short background looped.
#include "duet/render/synthetic_footage.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/io/motion_file.hpp"
#include "duet/vision/camera_rig.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

constexpr double kCmuUnitMm = 56.444;

MotionClip walk_vertices(Eigen::Index frames) {
  ReadOptions options;
  options.mm_per_unit = kCmuUnitMm;
  const MotionClip clip = read_motion(test::data_dir() / "cmu/18_01.bvh", options).clip;
  const auto mapping = find_vertex_mapping(clip.point_names);
  MotionClip vertices = body_vertices(slice_frames(clip, 1, frames), *mapping);
  return transformed(vertices, normalising_transform(vertices));
}

Camera front_camera() {
  return look_at_camera(160, 120, 150.0, Eigen::Vector3d(0, 1000, 5000),
                        Eigen::Vector3d(0, 900, 0));
}

TEST(SyntheticFootage, FramesInOrderEqualTheRenderersDrawing) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const MotionClip vertices = walk_vertices(5);
  const Camera camera = front_camera();
  SyntheticFootageOptions options;
  std::vector<long> order;
  const BodyRenderer renderer(camera);
  const SyntheticFootage done = render_synthetic_footage(
      camera, vertices, options, [&](long f, const cv::Mat& silhouette, const cv::Mat& shaded) {
        order.push_back(f);
        const RenderedBody own = renderer.shade(
            body_cones(body_vertex_matrix(vertices, f), options.body_size), options.shading);
        EXPECT_EQ(cv::countNonZero(silhouette != own.mask), 0) << "frame " << f;
        EXPECT_EQ(cv::norm(shaded, own.colour, cv::NORM_INF), 0.0) << "frame " << f;
        EXPECT_GT(cv::countNonZero(silhouette), 200);
      });
  EXPECT_EQ(done.frames, 5);
  EXPECT_EQ(order, (std::vector<long>{0, 1, 2, 3, 4}));
  EXPECT_EQ(done.pelvis_out_of_view, 0);
  EXPECT_FALSE(done.background_looped);
}

TEST(SyntheticFootage, NoiseIsSeededAndABackgroundIsLoopedAndResized) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const MotionClip vertices = walk_vertices(3);
  const Camera camera = front_camera();
  test::TempDir dir;
  // Two background frames of another size, for three frames of motion.
  for (int i = 0; i < 2; ++i)
    ASSERT_TRUE(cv::imwrite((dir.path() / cv::format("b%d.png", i)).string(),
                            cv::Mat(60, 80, CV_8UC3, cv::Scalar(10 + 100 * i, 20, 30))));
  SyntheticFootageOptions options;
  options.noise = SilhouetteNoise{0.05, 0.0};
  options.seed = 7;
  options.background = dir.path();
  std::vector<cv::Mat> first, second;
  std::vector<cv::Vec3b> corners;
  const SyntheticFootage done = render_synthetic_footage(
      camera, vertices, options, [&](long, const cv::Mat& silhouette, const cv::Mat& shaded) {
        first.push_back(silhouette.clone());
        corners.push_back(shaded.at<cv::Vec3b>(0, 0));
      });
  EXPECT_TRUE(done.background_looped);
  EXPECT_TRUE(done.background_resized);
  ASSERT_EQ(corners.size(), 3u);
  EXPECT_EQ(corners[0], cv::Vec3b(10, 20, 30));   // frame 0: the first background frame
  EXPECT_EQ(corners[1], cv::Vec3b(110, 20, 30));  // frame 1: the second
  EXPECT_EQ(corners[2], cv::Vec3b(10, 20, 30));   // frame 2: looped to the first
  // About 5 % of the pixels flipped; the same seed gives the same masks.
  const double flipped_in_corner = cv::countNonZero(first[0](cv::Rect(0, 0, 40, 40))) / 1600.0;
  EXPECT_NEAR(flipped_in_corner, 0.05, 0.02);
  (void)render_synthetic_footage(camera, vertices, options,
                                 [&](long, const cv::Mat& silhouette, const cv::Mat&) {
                                   second.push_back(silhouette.clone());
                                 });
  for (std::size_t f = 0; f < 3; ++f) EXPECT_EQ(cv::countNonZero(first[f] != second[f]), 0);

  options.noise = SilhouetteNoise{1.5, -1.0};
  EXPECT_THAT(options.problems(),
              ::testing::ElementsAre(
                  ::testing::StartsWith("noise: flip probability must be in [0, 1], got 1.5"),
                  ::testing::StartsWith("noise: blur sigma must be finite and ≥ 0 px, got -1")));
  EXPECT_THROW(render_synthetic_footage(camera, vertices, options, {}), InvalidArgument);
}

}  // namespace
}  // namespace duet
