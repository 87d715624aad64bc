// Point-light rendering (thesis §6.7, Fig. 6.20): a point becomes a disc centred where
// Camera::project puts it (hand-computed pinhole and a distorted camera), of the stated radius;
// missing and hidden points draw nothing; the second person's colour; the framing camera sees
// every point of both people.
#include "duet/render/point_light.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/core.hpp>

#include "duet/io/error.hpp"

namespace duet {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// At the world origin looking along +Z, f = 500 px, principal point (160, 120).
Camera test_camera() {
  Camera camera;
  camera.width = 320;
  camera.height = 240;
  camera.K << 500, 0, 160, 0, 500, 120, 0, 0, 1;
  return camera;
}

// Intensity-weighted centroid and total weight (in pixels of full brightness) of one channel.
struct Blob {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double area = 0.0;
};
Blob blob(const cv::Mat& image, int channel) {
  Blob b;
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      const double w = image.at<cv::Vec3b>(v, u)[channel] / 255.0;
      b.centre += w * Eigen::Vector2d(u, v);
      b.area += w;
    }
  }
  if (b.area > 0) b.centre /= b.area;
  return b;
}

TEST(PointLight, DiscIsCentredOnTheProjection) {
  const Camera camera = test_camera();
  // (100, −50, 2000) → u = 160 + 500·100/2000 = 185, v = 120 − 12.5 = 107.5; the other two put the
  // centre off the pixel grid in both directions.
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(100, -50, 2000), Eigen::Vector3d(13, 7, 1500),
                                   Eigen::Vector3d(-211, 83, 3100)}) {
    SCOPED_TRACE(x.transpose());
    const Eigen::Vector2d expected = camera.project(x);
    PointLightStyle style;
    style.radius_px = 5.0;
    const cv::Mat image = render_point_light(camera, {Eigen::Matrix3Xd(x)}, style);
    ASSERT_EQ(image.rows, 240);
    ASSERT_EQ(image.cols, 320);
    ASSERT_EQ(image.type(), CV_8UC3);
    const Blob b = blob(image, 0);
    // Anti-aliased disc: its centroid follows the 1/16-pixel centre; 0.1 px covers the
    // quantisation (1/32 px) and the rasteriser's asymmetric edge weights.
    EXPECT_NEAR(b.centre.x(), expected.x(), 0.1);
    EXPECT_NEAR(b.centre.y(), expected.y(), 0.1);
    // Area π r² = 78.5 px² to within the rim's rasterisation (10 %).
    EXPECT_NEAR(b.area, std::numbers::pi * 25.0, 0.1 * std::numbers::pi * 25.0);
  }
  // The hand-computed case, against the formula rather than project().
  const Blob b =
      blob(render_point_light(camera, {Eigen::Matrix3Xd(Eigen::Vector3d(100, -50, 2000))}), 1);
  EXPECT_NEAR(b.centre.x(), 185.0, 0.1);
  EXPECT_NEAR(b.centre.y(), 107.5, 0.1);
}

TEST(PointLight, FollowsTheCameraDistortion) {
  Camera camera = test_camera();
  camera.dist << -0.3, 0.1, 0, 0, 0;
  const Eigen::Vector3d x(600, 400, 2000);  // far off axis, where k1 moves the pixel a lot
  const Eigen::Vector2d distorted = camera.project(x);
  // Undistorted it would be at (310, 220); k1 = −0.3 pulls it in by several pixels.
  ASSERT_GT((distorted - Eigen::Vector2d(310, 220)).norm(), 5.0);
  const Blob b = blob(render_point_light(camera, {Eigen::Matrix3Xd(x)}), 2);
  EXPECT_NEAR(b.centre.x(), distorted.x(), 0.1);
  EXPECT_NEAR(b.centre.y(), distorted.y(), 0.1);
}

TEST(PointLight, MissingAndHiddenPointsDrawNothing) {
  const Camera camera = test_camera();
  Eigen::Matrix3Xd points(3, 2);
  points.col(0) = Eigen::Vector3d(kNaN, 0, 2000);
  points.col(1) = Eigen::Vector3d(0, 0, -2000);  // behind the camera
  const cv::Mat image = render_point_light(camera, {points});
  EXPECT_EQ(cv::countNonZero(image.reshape(1)), 0);
}

TEST(PointLight, SecondPersonIsWhiteUnlessAColourIsGiven) {
  const Camera camera = test_camera();
  const Eigen::Matrix3Xd a = Eigen::Vector3d(-200, 0, 2000);  // u = 110
  const Eigen::Matrix3Xd b = Eigen::Vector3d(200, 0, 2000);   // u = 210
  const cv::Mat same = render_point_light(camera, {a, b});
  EXPECT_EQ(same.at<cv::Vec3b>(120, 110), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(same.at<cv::Vec3b>(120, 210), cv::Vec3b(255, 255, 255));
  PointLightStyle style;
  style.colour_b = cv::Vec3b(0, 128, 255);
  const cv::Mat coloured = render_point_light(camera, {a, b}, style);
  EXPECT_EQ(coloured.at<cv::Vec3b>(120, 110), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(coloured.at<cv::Vec3b>(120, 210), cv::Vec3b(0, 128, 255));
  EXPECT_EQ(coloured.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 0));
}

TEST(PointLight, BadRadiusIsRefused) {
  PointLightStyle style;
  style.radius_px = 0.0;
  EXPECT_THROW(render_point_light(test_camera(), {}, style), InvalidArgument);
}

// Two people 1.5 m apart along x, facing each other, 1.8 m tall, moving a little.
MotionClip person(double x0, double phase) {
  MotionClip clip;
  clip.point_names = {"foot", "head", "hand"};
  clip.positions_mm.resize(20, 9);
  for (Eigen::Index f = 0; f < 20; ++f) {
    const double s = 100.0 * std::sin(0.3 * static_cast<double>(f) + phase);
    clip.positions_mm.row(f) << x0, 0, 0, x0, 1800, s, x0 + (x0 < 0 ? 400 : -400), 1200 + s, 0;
  }
  return clip;
}

TEST(FramingCamera, SeesEveryPointOfBothPeopleSideBySide) {
  const MotionClip a = person(-750, 0.0), b = person(750, 1.0);
  const Camera camera = framing_camera({&a, &b}, 640, 480, 0.1);
  EXPECT_NO_THROW(validate(camera, "framing"));
  double min_u = 1e9, max_u = -1e9, min_v = 1e9, max_v = -1e9;
  for (const MotionClip* clip : {&a, &b}) {
    for (Eigen::Index f = 0; f < clip->frames(); ++f) {
      for (Eigen::Index p = 0; p < clip->points(); ++p) {
        const Eigen::Vector2d px = camera.project(clip->point(f, p));
        min_u = std::min(min_u, px.x());
        max_u = std::max(max_u, px.x());
        min_v = std::min(min_v, px.y());
        max_v = std::max(max_v, px.y());
      }
    }
  }
  // Inside the frame with the 10 % margin: the principal point is the image centre
  // (319.5, 239.5) and the outermost point at most 0.9 of the half-size (288 px, 216 px) from it;
  // and filling it along one axis, since the focal length puts the outermost point on the margin.
  EXPECT_DOUBLE_EQ(camera.K(0, 2), 319.5);
  EXPECT_DOUBLE_EQ(camera.K(1, 2), 239.5);
  EXPECT_GE(min_u, 31.5 - 1e-6);
  EXPECT_LE(max_u, 607.5 + 1e-6);
  EXPECT_GE(min_v, 23.5 - 1e-6);
  EXPECT_LE(max_v, 455.5 + 1e-6);
  EXPECT_TRUE(std::abs(min_u - 31.5) < 1e-6 || std::abs(min_v - 23.5) < 1e-6 ||
              std::abs(max_u - 607.5) < 1e-6 || std::abs(max_v - 455.5) < 1e-6);
  // Side by side: A's and B's feet are ~1.5 m apart across the image, not along the view.
  const double u_a = camera.project(a.point(0, 0)).x();
  const double u_b = camera.project(b.point(0, 0)).x();
  EXPECT_GT(std::abs(u_a - u_b), 150.0);
  // Y up in the world is up in the image: the head is above the foot.
  EXPECT_LT(camera.project(a.point(0, 1)).y(), camera.project(a.point(0, 0)).y());
}

TEST(FramingCamera, RefusesClipsWithoutPoints) {
  MotionClip empty;
  empty.point_names = {"p"};
  empty.positions_mm = Eigen::MatrixXd::Constant(3, 3, kNaN);
  EXPECT_THROW(framing_camera({&empty}, 640, 480), InvalidArgument);
  EXPECT_THROW(framing_camera({&empty}, 0, 480), InvalidArgument);
}

}  // namespace
}  // namespace duet
