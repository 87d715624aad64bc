// Rendering truncated cones: single cones against their analytic
// outlines seen side-on and end-on, depth against closed-form ray intersections, occlusion,
// Lambert shading, sample points against the rendered mask, and the silhouette noise model.
#include "duet/render/body_renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

#include "duet/io/error.hpp"
#include "duet/render/sample_points.hpp"

namespace duet {
namespace {

// A camera at the world origin looking along +Z, f = 500 px, principal point on a pixel centre.
Camera test_camera() {
  Camera camera;
  camera.width = 320;
  camera.height = 240;
  camera.K << 500, 0, 160, 0, 500, 120, 0, 0, 1;
  return camera;
}

TruncatedCone cone(Eigen::Vector3d a, Eigen::Vector3d b, double ra, double rb) {
  TruncatedCone c;
  c.a_mm = a;
  c.b_mm = b;
  c.radius_a_mm = ra;
  c.radius_b_mm = rb;
  return c;
}

// Both silhouette renderers: the fast approximate outline and the exact ray cast.
enum class Renderer { Outline, RayCast };
cv::Mat silhouette(Renderer which, const Camera& camera, std::span<const TruncatedCone> cones) {
  const BodyRenderer renderer(camera);
  return which == Renderer::Outline ? renderer.silhouette(cones) : renderer.cast(cones).mask;
}
std::string renderer_name(const testing::TestParamInfo<Renderer>& info) {
  return info.param == Renderer::Outline ? "Outline" : "RayCast";
}

class SilhouetteOfOneCone : public testing::TestWithParam<Renderer> {};

// Side-on: axis along world x at depth 2000 mm, from x = −200 (r = 60) to x = +200 (r = 30).
// By hand: the ends project to columns 160 ∓ 50 with widths 2·60·500/2000 = 30 px and
// 2·30·500/2000 = 15 px; in between the outline is the straight trapezoid side.
TEST_P(SilhouetteOfOneCone, SideOnWidthsAndArea) {
  const Camera camera = test_camera();
  const std::vector<TruncatedCone> cones = {cone({-200, 0, 2000}, {200, 0, 2000}, 60, 30)};
  const cv::Mat mask = silhouette(GetParam(), camera, cones);
  // Widths 5 px inside each end: 30 − 15·0.05 and 15 + 15·0.05. Tolerance 1 px: each of the
  // two edges of a column is quantised to whole pixels (±0.5 px).
  const auto column_width = [&](int u) { return cv::countNonZero(mask.col(u)); };
  EXPECT_NEAR(column_width(115), 29.25, 1.0);
  EXPECT_NEAR(column_width(205), 15.75, 1.0);
  // Area: the trapezoid 100 px × (30 + 15)/2 plus the outer half of each end disc's ellipse.
  // Each disc is seen 5.7° off edge-on; its ellipse's semi-axis along x is half the spread of
  // 500·200/(2000 ± r), and across it is the radius in px (15, 7.5).
  const auto along = [](double r) { return 0.5 * 500 * 200 * (1 / (2000 - r) - 1 / (2000 + r)); };
  const double analytic =
      100 * (30 + 15) / 2.0 + 0.5 * std::numbers::pi * (15 * along(60) + 7.5 * along(30));
  // 3 %: about a quarter pixel along the 290 px perimeter, the quantisation of the boundary.
  EXPECT_NEAR(cv::countNonZero(mask), analytic, 0.03 * analytic);
  // Nothing outside the ends' columns (±2 px for the caps' 1.5 px bulge and quantisation).
  EXPECT_EQ(cv::countNonZero(mask.colRange(0, 108)), 0);
  EXPECT_EQ(cv::countNonZero(mask.colRange(213, 320)), 0);
}

// End-on, on the optical axis: the outline is the circle of the end whose projected radius is
// larger, r·500/z: 100·500/1800 = 27.8 px (near end wide) or 100·500/2200 = 22.7 px (far end).
struct EndOnCase {
  double near_radius;
  double far_radius;
  double expected_radius_px;
};
class EndOnCone : public testing::TestWithParam<std::tuple<Renderer, EndOnCase>> {};

TEST_P(EndOnCone, IsTheLargerEndCircle) {
  const auto [which, c] = GetParam();
  const Camera camera = test_camera();
  const std::vector<TruncatedCone> cones = {
      cone({0, 0, 1800}, {0, 0, 2200}, c.near_radius, c.far_radius)};
  const cv::Mat mask = silhouette(which, camera, cones);
  const double area = std::numbers::pi * c.expected_radius_px * c.expected_radius_px;
  // 2 %: the boundary quantisation of a 25 px circle (perimeter ≈ 160 px).
  EXPECT_NEAR(cv::countNonZero(mask), area, 0.02 * area);
  EXPECT_NEAR(cv::countNonZero(mask.row(120)), 2 * c.expected_radius_px, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Renderers, SilhouetteOfOneCone,
                         testing::Values(Renderer::Outline, Renderer::RayCast), renderer_name);
INSTANTIATE_TEST_SUITE_P(Renderers, EndOnCone,
                         testing::Combine(testing::Values(Renderer::Outline, Renderer::RayCast),
                                          testing::Values(EndOnCase{100, 60, 100 * 500 / 1800.0},
                                                          EndOnCase{60, 100, 100 * 500 / 2200.0})));

// Depth along the ray through pixel (160, 120 + k) of a cylinder of radius 50 along x at depth
// 2000: the ray (0, s, 1)·λ, s = k/500, meets y² + (z − 2000)² = 50² where
// (1 + s²)λ² − 4000λ + (2000² − 50²) = 0, the smaller root.
double cylinder_depth(int k) {
  const double s = k / 500.0;
  const double a = 1 + s * s, b = -4000.0, c = 2000.0 * 2000.0 - 2500.0;
  return (-b - std::sqrt(b * b - 4 * a * c)) / (2 * a);
}

class DepthOfCylinder : public testing::TestWithParam<int> {};
TEST_P(DepthOfCylinder, MatchesRayIntersection) {
  const int k = GetParam();
  const std::vector<TruncatedCone> cones = {cone({-300, 0, 2000}, {300, 0, 2000}, 50, 50)};
  const cv::Mat depth = render_depth(test_camera(), cones);
  // 0.01 mm: float storage of ~2000 (ulp 1.2e-4 mm) and double arithmetic.
  EXPECT_NEAR(depth.at<float>(120 + k, 160), cylinder_depth(k), 0.01);
}
INSTANTIATE_TEST_SUITE_P(Offsets, DepthOfCylinder, testing::Values(0, 5, 10, -11, 12));

TEST(Depth, TaperedConeAndCapByHand) {
  // Tapered cone side-on: at x = 0 the radius is (60 + 30)/2 = 45, so the central ray hits at
  // 2000 − 45. End-on: the central ray meets the near cap at exactly 1800. Empty pixels: +inf.
  const Camera camera = test_camera();
  const std::vector<TruncatedCone> side = {cone({-200, 0, 2000}, {200, 0, 2000}, 60, 30)};
  const std::vector<TruncatedCone> end = {cone({0, 0, 1800}, {0, 0, 2200}, 60, 100)};
  EXPECT_NEAR(render_depth(camera, side).at<float>(120, 160), 1955.0, 0.01);
  const cv::Mat end_depth = render_depth(camera, end);
  EXPECT_NEAR(end_depth.at<float>(120, 160), 1800.0, 0.01);
  EXPECT_TRUE(std::isinf(end_depth.at<float>(0, 0)));
}

// Two cylinders crossing in the image: A along x at depth 2000 (r 50), B along y at depth 3000
// (r 80). Whatever the order of the list, A wins where they overlap.
class Occlusion : public testing::TestWithParam<bool> {};
TEST_P(Occlusion, NearerConeWinsInDepthLabelAndColour) {
  const bool near_first = GetParam();
  const TruncatedCone near_cone = cone({-300, 0, 2000}, {300, 0, 2000}, 50, 50);
  const TruncatedCone far_cone = cone({0, -600, 3000}, {0, 600, 3000}, 80, 80);
  std::vector<TruncatedCone> cones = {near_cone, far_cone};
  if (!near_first) std::swap(cones[0], cones[1]);
  const int near_index = near_first ? 0 : 1;
  ShadingOptions options;
  options.light_direction = {0, 0, -1};  // towards the camera
  options.cone_colours = {cv::Vec3b(0, 0, 200), cv::Vec3b(0, 200, 0)};
  if (!near_first) std::swap(options.cone_colours[0], options.cone_colours[1]);
  const RenderedBody r = render_shaded(test_camera(), cones, options);
  EXPECT_EQ(r.label.at<short>(120, 160), near_index);
  EXPECT_NEAR(r.depth.at<float>(120, 160), 1950.0, 0.01);
  // Facing the light: intensity ambient + (1 − ambient)·1 = 1, the near cone's colour.
  EXPECT_EQ(r.colour.at<cv::Vec3b>(120, 160), cv::Vec3b(0, 0, 200));
  // 60 px below the centre only the far cylinder is hit; x² + (z − 3000)² = 80² with x = 0.
  EXPECT_EQ(r.label.at<short>(180, 160), 1 - near_index);
  EXPECT_NEAR(r.depth.at<float>(180, 160), 2920.0, 0.01);
  EXPECT_EQ(r.colour.at<cv::Vec3b>(180, 160), cv::Vec3b(0, 200, 0));
  EXPECT_EQ(r.colour.at<cv::Vec3b>(0, 0), cv::Vec3b(128, 128, 128));  // background
}
INSTANTIATE_TEST_SUITE_P(Orders, Occlusion, testing::Bool());

TEST(Shading, LambertOnACylinderByHand) {
  // At pixel (160, 120 + 10) the hit point is (0, s·z, z) with z from cylinder_depth; the
  // outward normal is (0, y, z − 2000)/50; light towards the camera (0, 0, −1) gives
  // N·L = (2000 − z)/50; intensity = 0.3 + 0.7·N·L on a base of 200.
  const std::vector<TruncatedCone> cones = {cone({-300, 0, 2000}, {300, 0, 2000}, 50, 50)};
  ShadingOptions options;
  options.light_direction = {0, 0, -1};
  options.colour = cv::Vec3b(200, 200, 200);
  const RenderedBody r = render_shaded(test_camera(), cones, options);
  const double n_dot_l = (2000.0 - cylinder_depth(10)) / 50.0;
  // ±1 grey level: the rounding to 8 bits.
  EXPECT_NEAR(r.colour.at<cv::Vec3b>(130, 160)[1], 200 * (0.3 + 0.7 * n_dot_l), 1.0);
}

// Property over random cones: interior samples inside the outline and the mask; edge samples on
// the outline and within 1.5 px of the mask's boundary.
TEST(SamplePoints, InsideAndOnTheRenderedMaskOfRandomCones) {
  const Camera camera = test_camera();
  const BodyRenderer renderer(camera);
  std::mt19937_64 rng(20240605);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  SampleWorkspace ws;
  int checked_edges = 0, checked_interior = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Vector3d a(250 * unit(rng), 180 * unit(rng), 2800 + 800 * unit(rng));
    Eigen::Vector3d direction(unit(rng), unit(rng), unit(rng));
    direction.normalize();
    const double length = 250 + 150 * unit(rng);
    const std::vector<TruncatedCone> cones = {
        cone(a, a + length * direction, 45 + 35 * unit(rng), 45 + 35 * unit(rng))};
    sample_points(camera, cones, 16, 24, ws);
    ASSERT_EQ(ws.edge.size(), 16u);
    ASSERT_EQ(ws.interior.size(), 24u);
    const cv::Mat mask = renderer.silhouette(cones);
    // Distance of every pixel to the nearest boundary pixel (mask minus its erosion).
    cv::Mat eroded, boundary, distance;
    cv::erode(mask, eroded, cv::Mat());
    cv::Mat not_boundary = (mask - eroded) == 0;
    cv::distanceTransform(not_boundary, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    std::vector<cv::Point2f> outline;
    append_outline(ws.projected[0], 32, outline);
    const cv::Rect image(1, 1, camera.width - 2, camera.height - 2);
    for (const auto& p : ws.interior) {
      const cv::Point pixel(cvRound(p.x), cvRound(p.y));
      if (!image.contains(pixel)) continue;
      EXPECT_GE(cv::pointPolygonTest(outline, p, true), -1e-3) << "trial " << trial;
      // A point within half a pixel of the outline may round onto an unfilled boundary pixel.
      if (cv::pointPolygonTest(outline, p, true) > 0.75) {
        EXPECT_EQ(mask.at<unsigned char>(pixel), 255) << "trial " << trial;
        ++checked_interior;
      }
    }
    for (const auto& p : ws.edge) {
      const cv::Point pixel(cvRound(p.x), cvRound(p.y));
      if (!image.contains(pixel)) continue;
      EXPECT_LT(std::abs(cv::pointPolygonTest(outline, p, true)), 0.05) << "trial " << trial;
      EXPECT_LE(distance.at<float>(pixel), 1.5) << "trial " << trial;
      ++checked_edges;
    }
  }
  EXPECT_GT(checked_edges, 500);  // most of the 960 edge samples fall in the image
  EXPECT_GT(checked_interior, 700);
}

TEST(SamplePoints, InvisibleConesGiveNothingAndStorageIsReused) {
  const Camera camera = test_camera();
  SampleWorkspace ws;
  const std::vector<TruncatedCone> behind = {cone({0, 0, -500}, {0, 100, -500}, 30, 30)};
  sample_points(camera, behind, 8, 8, ws);
  EXPECT_TRUE(ws.edge.empty());
  EXPECT_TRUE(ws.interior.empty());
  const std::vector<TruncatedCone> front = {cone({0, 0, 2000}, {0, 300, 2000}, 30, 30),
                                            cone({0, 0, 2000}, {300, 0, 2000}, 30, 30)};
  sample_points(camera, front, 8, 12, ws);
  const auto* edge_data = ws.edge.data();
  sample_points(camera, front, 8, 12, ws);
  EXPECT_EQ(ws.edge.data(), edge_data);
  EXPECT_EQ(ws.edge.size(), 16u);
  EXPECT_EQ(ws.interior.size(), 24u);
}

TEST(SilhouetteNoise, FlipFractionMatchesProbabilityAndSeedRepeats) {
  cv::Mat mask = cv::Mat::zeros(240, 320, CV_8U);
  std::mt19937_64 rng(7);
  add_silhouette_noise(mask, 0.1, 0.0, rng);
  // 76 800 Bernoulli(0.1) flips: standard deviation of the fraction 0.0011; 0.005 is 4.6 σ.
  EXPECT_NEAR(cv::countNonZero(mask) / 76800.0, 0.1, 0.005);
  cv::Mat again = cv::Mat::zeros(240, 320, CV_8U);
  std::mt19937_64 rng2(7);
  add_silhouette_noise(again, 0.1, 0.0, rng2);
  EXPECT_EQ(cv::countNonZero(mask != again), 0);
  EXPECT_THROW(add_silhouette_noise(mask, 1.5, 0.0, rng), InvalidArgument);
}

TEST(Renderer, RejectsABadCameraAndBackground) {
  Camera bad = test_camera();
  bad.K(0, 0) = 0;
  EXPECT_THROW(BodyRenderer{bad}, InvalidArgument);
  const std::vector<TruncatedCone> cones = {cone({0, 0, 2000}, {0, 300, 2000}, 30, 30)};
  EXPECT_THROW(render_shaded(test_camera(), cones, {}, cv::Mat::zeros(10, 10, CV_8UC3)),
               DimensionError);
}

}  // namespace
}  // namespace duet
