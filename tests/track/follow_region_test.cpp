// The region that follows a tracked person (follow_region.hpp): it holds the estimate's whole
// projected outline, grown by exactly the margin, clipped to the image; a lost estimate gives
// the whole image; keep_region zeroes everything outside.
#include "duet/track/follow_region.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "duet/io/error.hpp"
#include "duet/vision/camera_rig.hpp"

namespace duet {
namespace {

// One upright cone 1.6 m tall, radius 150 mm, at (x, 0, 0).
std::vector<TruncatedCone> post_at(double x) {
  return {TruncatedCone{Eigen::Vector3d(x, 0, 0), Eigen::Vector3d(x, 1600, 0), 150.0, 150.0, 0}};
}

TEST(FollowRegion, HoldsTheOutlineGrownByTheMargin) {
  const Camera camera =
      look_at_camera(640, 480, 500.0, Eigen::Vector3d(0, 800, -5000), Eigen::Vector3d(0, 800, 0));
  const BodyRenderer renderer(camera);
  const auto cones = post_at(0.0);
  const cv::Rect box = cv::boundingRect(renderer.silhouette(cones));
  ASSERT_GT(box.area(), 0);
  const cv::Rect region = follow_region(renderer, cones, 0.5, 0);
  const int gx = static_cast<int>(0.5 * box.width), gy = static_cast<int>(0.5 * box.height);
  EXPECT_EQ(region.x, box.x - gx);
  EXPECT_EQ(region.width, box.width + 2 * gx);
  // The post is 1.6 m tall seen from 5 m with f = 500: about 160 px, so it is grown by ~80 px
  // each way vertically and stays inside the 480-px image.
  EXPECT_EQ(region.y, box.y - gy);
  EXPECT_EQ(region.height, box.height + 2 * gy);
  EXPECT_EQ(region & box, box);
  // The minimum growth applies to a thin outline.
  const cv::Rect thin = follow_region(renderer, cones, 0.0, 12);
  EXPECT_EQ(thin, cv::Rect(box.x - 12, box.y - 12, box.width + 24, box.height + 24));
}

TEST(FollowRegion, ClipsToTheImageAndLooksEverywhereWhenLost) {
  const Camera camera =
      look_at_camera(320, 240, 250.0, Eigen::Vector3d(0, 800, -5000), Eigen::Vector3d(0, 800, 0));
  const BodyRenderer renderer(camera);
  const cv::Rect image(0, 0, 320, 240);
  EXPECT_EQ(follow_region(renderer, post_at(0.0), 50.0), image);  // grown past every edge
  EXPECT_EQ(follow_region(renderer, post_at(1e6), 0.35), image);  // outline misses the image
  EXPECT_THROW(follow_region(renderer, post_at(0.0), -0.1), InvalidArgument);
  EXPECT_THROW(follow_region(renderer, post_at(0.0), std::nan("")), InvalidArgument);
}

TEST(KeepRegion, ZeroesEverythingOutside) {
  cv::Mat mask(10, 12, CV_8U, cv::Scalar(255));
  const cv::Mat kept = keep_region(mask, cv::Rect(2, 3, 4, 5));
  EXPECT_EQ(cv::countNonZero(kept), 20);
  EXPECT_EQ(kept.at<unsigned char>(3, 2), 255);
  EXPECT_EQ(kept.at<unsigned char>(2, 2), 0);
  EXPECT_EQ(cv::countNonZero(mask), 120);  // the input is untouched
  EXPECT_EQ(cv::countNonZero(keep_region(mask, cv::Rect(50, 50, 3, 3))), 0);
}

}  // namespace
}  // namespace duet
