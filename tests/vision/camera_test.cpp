// Camera projection (hand-computed and against cv::projectPoints), ray casting, camera files.
#include "duet/vision/camera.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <random>

#include "duet/io/error.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

Camera simple_camera() {
  Camera c;
  c.width = 640;
  c.height = 480;
  c.K << 800, 0, 320, 0, 700, 240, 0, 0, 1;
  c.t = Eigen::Vector3d(0, 0, 1000);
  return c;
}

// A random camera looking at the origin from 2–6 m, with distortion of the size real lenses
// have (|k1| ≤ 0.3), so that points near the optical axis stay where OpenCV's model is monotone.
Camera random_camera(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Camera c;
  c.width = 640;
  c.height = 480;
  c.K << 500 + 300 * std::abs(u(rng)), 0.5 * u(rng), 320 + 20 * u(rng), 0,
      500 + 300 * std::abs(u(rng)), 240 + 20 * u(rng), 0, 0, 1;
  c.dist << 0.3 * u(rng), 0.1 * u(rng), 0.01 * u(rng), 0.01 * u(rng), 0.05 * u(rng);
  c.R = (Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()))
            .toRotationMatrix();
  c.t = Eigen::Vector3d(100 * u(rng), 100 * u(rng), 2000 + 2000 * std::abs(u(rng)));
  return c;
}

TEST(CameraProject, HandComputedPointsWithoutDistortion) {
  Camera c = simple_camera();
  // camera point (100, 50, 2000): u = 320 + 800·0.05, v = 240 + 700·0.025
  EXPECT_NEAR(c.project(Eigen::Vector3d(100, 50, 1000)).x(), 360.0, 1e-12);
  EXPECT_NEAR(c.project(Eigen::Vector3d(100, 50, 1000)).y(), 257.5, 1e-12);
  // R = rotation of +90° about y maps (x, y, z) → (z, y, −x): world (−2000, 100, 200) → camera
  // (200, 100, 2000) → (320 + 80, 240 + 35).
  c.R << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  c.t.setZero();
  const Eigen::Vector2d p = c.project(Eigen::Vector3d(-2000, 100, 200));
  EXPECT_NEAR(p.x(), 400.0, 1e-12);
  EXPECT_NEAR(p.y(), 275.0, 1e-12);
  EXPECT_NEAR(c.depth(Eigen::Vector3d(-2000, 100, 200)), 2000.0, 1e-12);
}

TEST(CameraProject, PointsBehindTheCameraAreNaN) {
  const Camera c = simple_camera();
  EXPECT_TRUE(std::isnan(c.project(Eigen::Vector3d(0, 0, -1500)).x()));
  EXPECT_TRUE(std::isnan(c.project(Eigen::Vector3d(0, 0, -1000)).y()));
}

TEST(CameraProject, MatchesOpenCvProjectPointsWithDistortion) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Camera c = random_camera(rng);
    c.K(0, 1) = 0.0;  // projectPoints has no skew term
    // Points within ±0.5 of the optical axis in normalised coordinates, 1–4 m ahead.
    const int n = 100;
    Eigen::Matrix3Xd world(3, n);
    for (int i = 0; i < n; ++i) {
      const double z = 1000 + 3000 * std::abs(u(rng));
      const Eigen::Vector3d camera_point(0.5 * z * u(rng), 0.5 * z * u(rng), z);
      world.col(i) = c.R.transpose() * (camera_point - c.t);
    }
    Eigen::Matrix2Xd pixels(2, n);
    c.project(world, pixels);

    std::vector<cv::Point3d> object;
    for (int i = 0; i < n; ++i) object.emplace_back(world(0, i), world(1, i), world(2, i));
    cv::Mat k_cv(3, 3, CV_64F), r_cv(3, 3, CV_64F), rvec, tvec(3, 1, CV_64F), dist_cv(5, 1, CV_64F);
    for (int i = 0; i < 3; ++i) {
      tvec.at<double>(i) = c.t[i];
      for (int j = 0; j < 3; ++j) {
        k_cv.at<double>(i, j) = c.K(i, j);
        r_cv.at<double>(i, j) = c.R(i, j);
      }
    }
    for (int i = 0; i < 5; ++i) dist_cv.at<double>(i) = c.dist[i];
    cv::Rodrigues(r_cv, rvec);
    std::vector<cv::Point2d> expected;
    cv::projectPoints(object, rvec, tvec, k_cv, dist_cv, expected);
    for (int i = 0; i < n; ++i) {
      // 1e-6 px: both evaluate the same polynomial in double; the Rodrigues round trip of R
      // costs ~1e-12 relative, i.e. ~1e-9 px.
      ASSERT_NEAR(pixels(0, i), expected[i].x, 1e-6) << "trial " << trial << " point " << i;
      ASSERT_NEAR(pixels(1, i), expected[i].y, 1e-6) << "trial " << trial << " point " << i;
      const Eigen::Vector2d single = c.project(Eigen::Vector3d(world.col(i)));
      ASSERT_EQ(single, pixels.col(i));
    }
  }
}

TEST(CameraProject, BatchChecksColumnCount) {
  const Camera c = simple_camera();
  Eigen::Matrix3Xd world = Eigen::Matrix3Xd::Zero(3, 4);
  Eigen::Matrix2Xd pixels(2, 3);
  EXPECT_THROW(c.project(world, pixels), DimensionError);
}

TEST(CameraPixelToPlane, RoundTripsThroughProjection) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Camera c = random_camera(rng);
    const double height = 900 * u(rng);
    const Eigen::Vector3d world(1500 * u(rng), height, 1500 * u(rng));
    const Eigen::Vector2d pixel = c.project(world);
    if (!pixel.allFinite() || (c.to_camera(world).head<2>() / c.depth(world)).norm() > 0.5) {
      continue;  // outside the region where the random distortion is known to be invertible
    }
    const Eigen::Vector3d back = c.pixel_to_plane(pixel, height);
    EXPECT_NEAR(back.y(), height, 1e-6);
    // 1e-6 mm on points ~1–6 m away: undistortPoints iterates to 1e-14.
    EXPECT_NEAR((back - world).norm(), 0.0, 1e-6) << "trial " << trial;
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

TEST(CameraPixelToPlane, HandComputedRayAndFailures) {
  // Camera 2 m above the ground looking horizontally along +z (y down in the image): R maps
  // world (x, y, z) → camera (x, −y, z), centre (0, 2000, 0) → t = R·(−centre) = (0, 2000, 0).
  Camera c = simple_camera();
  c.R << 1, 0, 0, 0, -1, 0, 0, 0, 1;
  c.t = Eigen::Vector3d(0, 2000, 0);
  // Pixel row 240 + 700·0.5: ray (0, 0.5, 1) in camera = (0, −0.5, 1) in world, hits y = 0 at z = 4
  // m.
  const Eigen::Vector3d ground = c.pixel_to_plane(Eigen::Vector2d(320, 590));
  EXPECT_NEAR(ground.x(), 0.0, 1e-9);
  EXPECT_NEAR(ground.y(), 0.0, 1e-9);
  EXPECT_NEAR(ground.z(), 4000.0, 1e-9);
  EXPECT_THROW(c.pixel_to_plane(Eigen::Vector2d(320, 240)), NumericalError);  // parallel
  EXPECT_THROW(c.pixel_to_plane(Eigen::Vector2d(320, 100)), NumericalError);  // above horizon
}

TEST(CameraFile, RoundTripIsExact) {
  std::mt19937 rng(3);
  test::TempDir dir;
  for (int trial = 0; trial < 10; ++trial) {
    const Camera c = random_camera(rng);
    write_camera(dir / "cam.json", c);
    const Camera back = read_camera(dir / "cam.json");
    EXPECT_EQ(back.width, c.width);
    EXPECT_EQ(back.height, c.height);
    EXPECT_EQ(back.K, c.K);  // JSON numbers are written with round-trip precision
    EXPECT_EQ(back.dist, c.dist);
    EXPECT_EQ(back.R, c.R);
    EXPECT_EQ(back.t, c.t);
  }
}

TEST(CameraFile, ReadsNestedRows) {
  test::TempDir dir;
  test::write_text(dir / "cam.json", R"({"width": 640, "height": 480,
    "K": [[800, 0, 320], [0, 700, 240], [0, 0, 1]], "dist": [0.1, 0, 0, 0, 0],
    "R": [[0, 0, 1], [0, 1, 0], [-1, 0, 0]], "t": [1, 2, 3]})");
  const Camera c = read_camera(dir / "cam.json");
  EXPECT_EQ(c.K(0, 2), 320.0);
  EXPECT_EQ(c.K(1, 1), 700.0);
  EXPECT_EQ(c.R(0, 2), 1.0);
  EXPECT_EQ(c.R(2, 0), -1.0);
  EXPECT_EQ(c.dist[0], 0.1);
  EXPECT_EQ(c.t[2], 3.0);
}

struct BadCameraCase {
  std::string name;
  std::string json;
  std::vector<std::string> message_parts;
};

class BadCameraFile : public ::testing::TestWithParam<BadCameraCase> {};

TEST_P(BadCameraFile, IsAParseErrorNamingFileAndProblem) {
  test::TempDir dir;
  const auto path = dir / "bad.json";
  test::write_text(path, GetParam().json);
  try {
    read_camera(path);
    FAIL() << "no error for " << GetParam().name;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), path.string());
    for (const auto& part : GetParam().message_parts) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "message '" << e.what() << "' lacks '" << part << "'";
    }
  }
}

const std::string kGoodRest =
    R"("dist": [0, 0, 0, 0, 0], "R": [1, 0, 0, 0, 1, 0, 0, 0, 1], "t": [0, 0, 0]})";

INSTANTIATE_TEST_SUITE_P(
    Cases, BadCameraFile,
    ::testing::Values(
        BadCameraCase{
            "missing_K", R"({"width": 640, "height": 480, )" + kGoodRest, {"missing key 'K'"}},
        BadCameraCase{"K_of_8",
                      R"({"width": 640, "height": 480, "K": [1,0,0,0,1,0,0,0], )" + kGoodRest,
                      {"key 'K'", "9 numbers", "got 8 values"}},
        BadCameraCase{"K_rows_of_2",
                      R"({"width": 640, "height": 480, "K": [[1,0],[0,1],[0,0]], )" + kGoodRest,
                      {"key 'K'", "3 rows of 3"}},
        BadCameraCase{
            "t_NaN_as_null",
            R"({"width": 640, "height": 480, "K": [800,0,320,0,800,240,0,0,1], "dist": [0,0,0,0,0],
                          "R": [1,0,0,0,1,0,0,0,1], "t": [0, null, 0]})",
            {"key 't'", "NaN"}},
        BadCameraCase{
            "t_string",
            R"({"width": 640, "height": 480, "K": [800,0,320,0,800,240,0,0,1], "dist": [0,0,0,0,0],
                          "R": [1,0,0,0,1,0,0,0,1], "t": [0, "x", 0]})",
            {"key 't'", "string"}},
        BadCameraCase{
            "singular_K",
            R"({"width": 640, "height": 480, "K": [0,0,320,0,800,240,0,0,1], )" + kGoodRest,
            {"K is singular"}},
        BadCameraCase{
            "scaled_R",
            R"({"width": 640, "height": 480, "K": [800,0,320,0,800,240,0,0,1], "dist": [0,0,0,0,0],
                          "R": [2,0,0,0,2,0,0,0,2], "t": [0,0,0]})",
            {"R is not a rotation"}},
        BadCameraCase{
            "reflection_R",
            R"({"width": 640, "height": 480, "K": [800,0,320,0,800,240,0,0,1], "dist": [0,0,0,0,0],
                          "R": [-1,0,0,0,1,0,0,0,1], "t": [0,0,0]})",
            {"R is not a rotation", "det R = -1"}},
        BadCameraCase{
            "zero_width",
            R"({"width": 0, "height": 480, "K": [800,0,320,0,800,240,0,0,1], )" + kGoodRest,
            {"width must be > 0"}},
        BadCameraCase{
            "width_not_integer",
            R"({"width": "640", "height": 480, "K": [800,0,320,0,800,240,0,0,1], )" + kGoodRest,
            {"key 'width'"}},
        BadCameraCase{"not_json", "{\"width\": 640,\n  oops", {"JSON", "byte offset"}}),
    [](const auto& test_case) { return test_case.param.name; });

TEST(CameraValidate, ListsEveryProblem) {
  Camera c = simple_camera();
  c.width = 0;
  c.height = -5;
  c.K(1, 1) = 0.0;
  c.R(0, 0) = 1.5;
  try {
    validate(c, "test camera");
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    for (const char* part : {"test camera", "width must be > 0", "height must be > 0",
                             "K is singular", "R is not a rotation"}) {
      EXPECT_NE(m.find(part), std::string::npos) << m << " lacks " << part;
    }
  }
  c = simple_camera();
  c.t[0] = std::nan("");
  EXPECT_THROW(validate(c, "nan camera"), InvalidArgument);
  EXPECT_NO_THROW(validate(simple_camera(), "good camera"));
}

TEST(CameraFile, MissingFileIsIoError) {
  EXPECT_THROW(read_camera("/nonexistent/duet/cam.json"), IoError);
}

}  // namespace
}  // namespace duet
