// Tsai import: rotation convention, κ1 → OpenCV fit against Tsai's own forward model, the PETS
// 2009 View_001 camera's geometry.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

#include "duet/io/error.hpp"
#include "duet/vision/camera.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

// Tsai's forward model written independently of camera_from_tsai: world → camera with
// Willson's r1..r9 (cal_main.c), perspective onto the sensor in mm, then the distorted radius
// solved from r_u = r_d (1 + κ1 r_d²) by Newton's method, then pixels.
Eigen::Vector2d tsai_pixel(const TsaiCalibration& t, const Eigen::Vector3d& pets_world) {
  const double sa = std::sin(t.rx), ca = std::cos(t.rx), sb = std::sin(t.ry), cb = std::cos(t.ry),
               sg = std::sin(t.rz), cg = std::cos(t.rz);
  Eigen::Matrix3d r;
  r << cb * cg, cg * sa * sb - ca * sg, sa * sg + ca * cg * sb,  //
      cb * sg, sa * sb * sg + ca * cg, ca * sb * sg - cg * sa,   //
      -sb, cb * sa, ca * cb;
  const Eigen::Vector3d c = r * pets_world + Eigen::Vector3d(t.tx_mm, t.ty_mm, t.tz_mm);
  const double xu = t.focal_mm * c.x() / c.z(), yu = t.focal_mm * c.y() / c.z();
  const double ru = std::hypot(xu, yu);
  double rd = ru;
  for (int i = 0; i < 50; ++i)
    rd -= (rd * (1 + t.kappa1_per_mm2 * rd * rd) - ru) / (1 + 3 * t.kappa1_per_mm2 * rd * rd);
  const double scale = ru > 0 ? rd / ru : 1.0;
  return {t.sx * xu * scale / t.dpx_mm + t.cx_px, yu * scale / t.dpy_mm + t.cy_px};
}

TsaiCalibration pets_like(double kappa1) {
  TsaiCalibration t;
  t.width = 768;
  t.height = 576;
  t.focal_mm = 5.555;
  t.kappa1_per_mm2 = kappa1;
  t.cx_px = 324.2;
  t.cy_px = 282.6;
  t.sx = 1.094;
  t.dpx_mm = 5.127e-3;
  t.dpy_mm = 4.65e-3;
  t.tx_mm = 828.7;
  t.ty_mm = -3175.5;
  t.tz_mm = 35469.3;
  t.rx = 2.0405;
  t.ry = -0.8934;
  t.rz = -0.4306;
  return t;
}

// Pixels reached by PETS-world ground points inside the image (z = 0 plane, Tsai's world).
void expect_matches_tsai(const TsaiCalibration& t, double tolerance_px) {
  double fit_rms = -1.0;
  const Camera cam = camera_from_tsai(t, &fit_rms);
  EXPECT_GE(fit_rms, 0.0);
  EXPECT_LT(fit_rms, tolerance_px);
  const Eigen::Matrix3d m = duet_from_tsai_world();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-40000.0, 40000.0), h(0.0, 2000.0);
  int inside = 0;
  for (int i = 0; i < 20000 && inside < 500; ++i) {
    const Eigen::Vector3d pets(u(rng), u(rng), h(rng));
    const Eigen::Vector2d expected = tsai_pixel(t, pets);
    if (!(expected.x() >= 0 && expected.x() < t.width && expected.y() >= 0 &&
          expected.y() < t.height)) {
      continue;
    }
    const Eigen::Vector2d got = cam.project(m * pets);
    ASSERT_NEAR((got - expected).norm(), 0.0, tolerance_px) << "PETS point " << pets.transpose();
    ++inside;
  }
  EXPECT_EQ(inside, 500);
}

TEST(TsaiImport, WithoutDistortionIsAPinholeExactly) {
  // κ1 = 0: the fit must give zero coefficients and the projection is exact to rounding.
  expect_matches_tsai(pets_like(0.0), 1e-9);
  EXPECT_EQ(camera_from_tsai(pets_like(0.0)).dist.norm(), 0.0);
}

TEST(TsaiImport, RadialFitReproducesTsaiForwardModel) {
  // PETS's κ1, and 4× it (a strong wide-angle lens); 0.01 px / 0.05 px is far below the
  // half-pixel a silhouette can resolve, and the three-term OpenCV series fits a one-term
  // inverse model to that accuracy over this field of view.
  expect_matches_tsai(pets_like(5.1113e-3), 0.01);
  expect_matches_tsai(pets_like(4 * 5.1113e-3), 0.05);
}

TEST(TsaiImport, WorldChangeIsAProperRotation) {
  const Eigen::Matrix3d m = duet_from_tsai_world();
  EXPECT_NEAR((m * m.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(m.determinant(), 1.0, 1e-15);
  // PETS up (z) becomes duet up (y).
  EXPECT_EQ(m * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY());
}

TEST(TsaiImport, Pets2009View001) {
  DUET_REQUIRE_DATA("calib/pets2009_view001/View_001.xml");
  const auto path = test::data_dir() / "calib/pets2009_view001/View_001.xml";
  const TsaiCalibration t = read_tsai_calibration(path);
  EXPECT_EQ(t.width, 768);
  EXPECT_EQ(t.height, 576);
  EXPECT_DOUBLE_EQ(t.focal_mm, 5.5549183034);  // pinned from the file
  EXPECT_DOUBLE_EQ(t.rz, -0.43056124791);
  const Camera cam = import_tsai_camera(path);
  EXPECT_NO_THROW(validate(cam, "PETS"));
  // K from Tsai's parameters by hand: fx = sx f / dpx, fy = f / dpy.
  EXPECT_NEAR(cam.K(0, 0), 1.0937855397 * 5.5549183034 / 5.1273271277e-3, 1e-9);
  EXPECT_NEAR(cam.K(1, 1), 5.5549183034 / 4.65e-3, 1e-9);
  // A camera on a building: a few metres above the ground.
  const Eigen::Vector3d centre = cam.centre_world();
  EXPECT_GT(centre.y(), 3000.0);
  EXPECT_LT(centre.y(), 20000.0);
  // The image centre looks down onto the ground in front, within a plausible street distance.
  const Eigen::Vector3d hit = cam.pixel_to_plane(Eigen::Vector2d(384, 288));
  EXPECT_NEAR(hit.y(), 0.0, 1e-6);
  EXPECT_GT(cam.depth(hit), 5000.0);
  EXPECT_LT(cam.depth(hit), 60000.0);
  // The horizon (far ground points in the viewing direction) lies above the image: every
  // image row sees ground.
  Eigen::Vector3d forward = cam.R.row(2).transpose();
  forward.y() = 0.0;
  const Eigen::Vector3d far_ground =
      centre + 1e8 * forward.normalized() - Eigen::Vector3d(0, centre.y(), 0);
  EXPECT_LT(cam.project(far_ground).y(), 0.0);
  // Ground points from the bottom corners project back where they came from.
  for (const Eigen::Vector2d& pixel :
       {Eigen::Vector2d(10, 570), Eigen::Vector2d(760, 570), Eigen::Vector2d(384, 100)}) {
    const Eigen::Vector3d ground = cam.pixel_to_plane(pixel);
    EXPECT_NEAR((cam.project(ground) - pixel).norm(), 0.0, 1e-6);
  }
  // And against Tsai's own model on the real parameters.
  expect_matches_tsai(t, 0.01);
}

TEST(TsaiImport, MissingAttributeNamesElementAndLine) {
  test::TempDir dir;
  const auto path = dir / "bad.xml";
  test::write_text(
      path,
      "<Camera>\n<Geometry width=\"768\" height=\"576\" dpx=\"0.005\" dpy=\"0.005\"/>\n"
      "<Intrinsic focal=\"5\" cx=\"1\" cy=\"2\" sx=\"1\"/>\n"
      "<Extrinsic tx=\"0\" ty=\"0\" tz=\"1\" rx=\"0\" ry=\"0\" rz=\"0\"/></Camera>\n");
  try {
    read_tsai_calibration(path);
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().line, 3);
    EXPECT_NE(std::string(e.what()).find("kappa1"), std::string::npos) << e.what();
  }
  test::write_text(path, "<Camera><Geometry width=\"768\"/></Camera>");
  EXPECT_THROW(read_tsai_calibration(path), ParseError);
  EXPECT_THROW(read_tsai_calibration(dir / "absent.xml"), IoError);
}

}  // namespace
}  // namespace duet
