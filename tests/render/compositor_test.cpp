// Compositing (docs/render.md §Compositing): a synthetic scene whose occlusion order is known by
// construction — a character cylinder 5 m from the camera, a "real person" cylinder in front of
// it or behind it — checks where the character's pixels go, where the real pixels win, where the
// ground shadow falls (worked out by hand), and Lambert shading at one pixel.
#include "duet/render/compositor.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/core.hpp>

#include "duet/io/error.hpp"
#include "duet/vision/camera_rig.hpp"

namespace duet {
namespace {

constexpr int kWidth = 320;
constexpr int kHeight = 240;

// Eye height 1 m, 5 m in front of the origin, looking horizontally along −Z; f = 400 px.
Camera level_camera() {
  return look_at_camera(kWidth, kHeight, 400.0, {0, 1000, 5000}, {0, 1000, 0});
}
// Looking down at the ground at about 31° from 3 m up, so that shadows on it cover many pixels.
Camera high_camera() { return look_at_camera(kWidth, kHeight, 400.0, {0, 3000, 5000}, {0, 0, 0}); }

TruncatedCone cylinder(const Eigen::Vector3d& base, double height, double radius) {
  TruncatedCone c;
  c.a_mm = base;
  c.b_mm = base + Eigen::Vector3d(0, height, 0);
  c.radius_a_mm = radius;
  c.radius_b_mm = radius;
  return c;
}

// A textured frame, so that "the real pixel" and "the character's pixel" never agree by chance.
cv::Mat textured_frame() {
  cv::Mat frame(kHeight, kWidth, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(frame, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
  return frame;
}

CompositorOptions no_shadow() {
  CompositorOptions options;
  options.shadow_opacity = 0.0;
  return options;
}

long count(const cv::Mat& mask) { return cv::countNonZero(mask); }
long count_differences(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  if (diff.channels() > 1) diff = diff.reshape(1);
  return cv::countNonZero(diff);
}

const std::vector<TruncatedCone> kCharacter = {cylinder({0, 0, 0}, 1800, 250)};
// 2 m nearer the camera than the character (depth ≈ 2800–3000 mm against ≈ 4750–5000 mm
// everywhere they overlap), shifted 100 mm to the right so that it covers the character's
// middle: 53 px wide around column 172.8 against the character's 40 px around 159.5.
const std::vector<TruncatedCone> kNearPerson = {cylinder({100, 0, 2000}, 1700, 200)};
// The same person 2 m behind the character.
const std::vector<TruncatedCone> kFarPerson = {cylinder({100, 0, -2000}, 1700, 200)};

TEST(Compositor, CharacterPixelsAppearExactlyWhereItsProjectionSays) {
  const Camera camera = level_camera();
  const Compositor compositor(camera, no_shadow());
  const cv::Mat frame = textured_frame();
  const CompositeLayers layers = compositor.composite(frame, kCharacter);

  const BodyRenderer renderer(camera);
  const RenderedBody cast = renderer.cast(kCharacter);
  // 40 px × 144 px by hand (2·250·400/5000 wide, 1800·400/5000 tall), plus the end caps seen
  // from slightly above and below: a sanity bound, not the reference.
  ASSERT_GT(count(cast.mask), 5000);
  ASSERT_LT(count(cast.mask), 7000);
  EXPECT_EQ(count_differences(layers.character_mask, cast.mask), 0);
  EXPECT_EQ(count(layers.occluded), 0);
  EXPECT_EQ(count(layers.shadow), 0);

  // Outside the mask the frame is untouched; inside, the pixel is the shaded character.
  cv::Mat outside;
  cv::bitwise_not(cast.mask, outside);
  cv::Mat image_outside, frame_outside;
  layers.image.copyTo(image_outside, outside);
  frame.copyTo(frame_outside, outside);
  EXPECT_EQ(count_differences(image_outside, frame_outside), 0);
  const cv::Mat shaded = renderer.shade(kCharacter, compositor.options().shading, frame).colour;
  EXPECT_EQ(count_differences(layers.image, shaded), 0);
  // And the character really changes the frame inside its mask.
  EXPECT_GT(count_differences(layers.image, frame), 5000);
}

// The person region: the tracked body's mask cut to the columns left of 170 (the silhouette
// "says" the right part of the body is background). Geometrically the person is nearer than
// the character at every pixel they share, so the expected occlusion is a pure mask
// intersection: character ∧ person body ∧ silhouette.
TEST(Compositor, RealPixelsWinWhereThePersonIsNearerAndInsideTheSilhouette) {
  const Camera camera = level_camera();
  const Compositor compositor(camera, no_shadow());
  const cv::Mat frame = textured_frame();
  const BodyRenderer renderer(camera);
  const cv::Mat character_mask = renderer.cast(kCharacter).mask;
  const cv::Mat person_mask = renderer.cast(kNearPerson).mask;
  cv::Mat silhouette = person_mask.clone();
  silhouette.colRange(170, kWidth).setTo(0);

  const CompositeLayers layers = compositor.composite(frame, kCharacter, kNearPerson, silhouette);
  cv::Mat expected_occluded;
  cv::bitwise_and(character_mask, silhouette, expected_occluded);
  ASSERT_GT(count(expected_occluded), 1000);  // columns 140..169 of the character
  EXPECT_EQ(count_differences(layers.occluded, expected_occluded), 0);

  // Real pixels where occluded.
  cv::Mat image_there, frame_there;
  layers.image.copyTo(image_there, expected_occluded);
  frame.copyTo(frame_there, expected_occluded);
  EXPECT_EQ(count_differences(image_there, frame_there), 0);

  // Inside the person's body but outside the silhouette, the character is drawn: the silhouette
  // decides where the real person is, the body only how far away.
  cv::Mat outside_silhouette, character_wins;
  cv::bitwise_and(character_mask, person_mask, character_wins);
  cv::bitwise_not(silhouette, outside_silhouette);
  cv::bitwise_and(character_wins, outside_silhouette, character_wins);
  ASSERT_GT(count(character_wins), 1000);  // columns 170..179
  const cv::Mat shaded = renderer.shade(kCharacter, compositor.options().shading, frame).colour;
  cv::Mat image_wins, shaded_wins;
  layers.image.copyTo(image_wins, character_wins);
  shaded.copyTo(shaded_wins, character_wins);
  EXPECT_EQ(count_differences(image_wins, shaded_wins), 0);

  // The drawn mask is the character less the occluded pixels.
  cv::Mat expected_drawn;
  cv::bitwise_not(expected_occluded, expected_drawn);
  cv::bitwise_and(character_mask, expected_drawn, expected_drawn);
  EXPECT_EQ(count_differences(layers.character_mask, expected_drawn), 0);
}

TEST(Compositor, WithoutASilhouetteThePersonsRenderedMaskIsUsed) {
  const Camera camera = level_camera();
  const Compositor compositor(camera, no_shadow());
  const BodyRenderer renderer(camera);
  const CompositeLayers layers = compositor.composite(textured_frame(), kCharacter, kNearPerson);
  cv::Mat expected;
  cv::bitwise_and(renderer.cast(kCharacter).mask, renderer.cast(kNearPerson).mask, expected);
  ASSERT_GT(count(expected), 2000);
  EXPECT_EQ(count_differences(layers.occluded, expected), 0);
}

TEST(Compositor, CharacterWinsWhereThePersonIsFarther) {
  const Camera camera = level_camera();
  const Compositor compositor(camera, no_shadow());
  const cv::Mat frame = textured_frame();
  const BodyRenderer renderer(camera);
  // The far person's silhouette overlaps the character (the whole person region given as mask).
  const cv::Mat silhouette = renderer.cast(kFarPerson).mask;
  cv::Mat overlap;
  cv::bitwise_and(silhouette, renderer.cast(kCharacter).mask, overlap);
  ASSERT_GT(count(overlap), 1000);

  const CompositeLayers layers = compositor.composite(frame, kCharacter, kFarPerson, silhouette);
  EXPECT_EQ(count(layers.occluded), 0);
  EXPECT_EQ(count_differences(layers.character_mask, renderer.cast(kCharacter).mask), 0);
  const CompositeLayers alone = compositor.composite(frame, kCharacter);
  EXPECT_EQ(count_differences(layers.image, alone.image), 0);
}

// The shadow of a known point, by hand. Light L = (1, 2, 0) (up and to +x). The character's
// axis point p = (0, 900, 0) casts its shadow at p − (p_y / L_y)·L = (0, 900, 0) − 450·(1, 2, 0)
// = (−450, 0, 0); its top centre (0, 1800, 0) at (−900, 0, 0). The shadow strip runs from the
// foot to x = −900 ± 250 mm (the top disc's shadow, radius 250) across z ∈ [−250, 250].
TEST(Compositor, ShadowDarkensTheGroundWhereTheGeometricShadowFalls) {
  const Camera camera = high_camera();
  CompositorOptions options;
  options.shading.light_direction = Eigen::Vector3d(1, 2, 0);
  options.shadow_opacity = 0.5;
  options.shadow_softness_px = 2.0;
  const Compositor compositor(camera, options);
  EXPECT_TRUE(compositor.ground_shadow_of({0, 900, 0}).isApprox(Eigen::Vector3d(-450, 0, 0)));
  EXPECT_TRUE(compositor.ground_shadow_of({0, 1800, 0}).isApprox(Eigen::Vector3d(-900, 0, 0)));

  const cv::Mat frame(kHeight, kWidth, CV_8UC3, cv::Scalar(200, 200, 200));
  const CompositeLayers layers = compositor.composite(frame, kCharacter);
  const auto pixel_of = [&](const Eigen::Vector3d& world) {
    const Eigen::Vector2d p = camera.project(world);
    return cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
  };
  const auto value_at = [&](const Eigen::Vector3d& world) {
    const cv::Point p = pixel_of(world);
    EXPECT_EQ(layers.character_mask.at<unsigned char>(p), 0) << "the character hides " << p;
    return layers.image.at<cv::Vec3b>(p);
  };
  // Deep inside the shadow (the strip is about 20 px across there, the blur 2 px): full
  // coverage, 200 · (1 − 0.5) = 100 (±1 for the coverage's 8-bit rounding).
  for (const Eigen::Vector3d& inside : {Eigen::Vector3d(-450, 0, 0), Eigen::Vector3d(-700, 0, 0)}) {
    const cv::Vec3b v = value_at(inside);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(v[ch], 100, 1) << inside.transpose();
  }
  // The shadow of the top centre lies inside the top disc's shadow: darkened, if less than
  // fully only where the blur reaches (the disc's shadow is > 8 px across there).
  EXPECT_LT(value_at({-900, 0, 0})[0], 110);
  // Away from it — beyond the tip, on the lit side, in front of the strip — untouched.
  for (const Eigen::Vector3d& outside :
       {Eigen::Vector3d(-1400, 0, 0), Eigen::Vector3d(600, 0, 0), Eigen::Vector3d(-450, 0, 700)}) {
    EXPECT_EQ(value_at(outside), cv::Vec3b(200, 200, 200)) << outside.transpose();
  }
  // The darkening follows the documented law at every pixel the character does not cover.
  long checked = 0;
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      if (layers.character_mask.at<unsigned char>(v, u) != 0) continue;
      const double coverage = layers.shadow.at<unsigned char>(v, u) / 255.0;
      const double expected = 200.0 * (1.0 - 0.5 * coverage);
      ASSERT_NEAR(layers.image.at<cv::Vec3b>(v, u)[1], expected, 0.5 + 1e-9) << u << "," << v;
      checked += coverage > 0.0;
    }
  }
  EXPECT_GT(checked, 500);

  // Light from the other side: the shadow moves to +x.
  options.shading.light_direction = Eigen::Vector3d(-1, 2, 0);
  const CompositeLayers mirrored = Compositor(camera, options).composite(frame, kCharacter);
  EXPECT_EQ(mirrored.image.at<cv::Vec3b>(pixel_of({-450, 0, 0})), cv::Vec3b(200, 200, 200));
  EXPECT_NEAR(mirrored.image.at<cv::Vec3b>(pixel_of({450, 0, 0}))[0], 100, 1);
}

TEST(Compositor, ShadowIsNotDrawnOnTheRealPerson) {
  const Camera camera = high_camera();
  CompositorOptions options;
  options.shading.light_direction = Eigen::Vector3d(1, 2, 0);
  options.shadow_opacity = 0.5;
  options.shadow_softness_px = 0.0;
  const Compositor compositor(camera, options);
  const cv::Mat frame(kHeight, kWidth, CV_8UC3, cv::Scalar(200, 200, 200));
  const CompositeLayers alone = compositor.composite(frame, kCharacter);
  // A silhouette covering the whole left half, where the shadow falls.
  cv::Mat silhouette = cv::Mat::zeros(kHeight, kWidth, CV_8U);
  silhouette.colRange(0, 130).setTo(255);
  cv::Mat shadow_under;
  alone.shadow.copyTo(shadow_under, silhouette);
  ASSERT_GT(count(shadow_under), 200);
  const CompositeLayers with_person =
      compositor.composite(frame, kCharacter, std::vector<TruncatedCone>{}, silhouette);
  cv::Mat left = with_person.image.colRange(0, 130);
  EXPECT_EQ(count_differences(left, cv::Mat(kHeight, 130, CV_8UC3, cv::Scalar::all(200))), 0);
  EXPECT_EQ(count(with_person.shadow.colRange(0, 130)), 0);
}

// Lambert at one pixel, by hand: the ray through pixel (162, 110) meets the cylinder
// x² + z² = 250² on its front; the normal there is (x, 0, z)/250; the colour is
// base · (ambient + (1 − ambient) · max(0, N·L)).
TEST(Compositor, LightDirectionChangesShadingAsLambertPredicts) {
  const Camera camera = level_camera();
  const cv::Point pixel(162, 110);
  // The ray, from the camera's own definition: K⁻¹ (u, v, 1) in the camera frame, Rᵀ to world.
  const Eigen::Vector3d in_camera((pixel.x - camera.K(0, 2)) / camera.K(0, 0),
                                  (pixel.y - camera.K(1, 2)) / camera.K(1, 1), 1.0);
  const Eigen::Vector3d d = camera.R.transpose() * in_camera;
  const Eigen::Vector3d c = camera.centre_world();
  // |(c + λd)_xz|² = 250²: a λ² + b λ + k = 0, the nearer root.
  const double a = d.x() * d.x() + d.z() * d.z();
  const double b = 2 * (c.x() * d.x() + c.z() * d.z());
  const double k = c.x() * c.x() + c.z() * c.z() - 250.0 * 250.0;
  const double lambda = (-b - std::sqrt(b * b - 4 * a * k)) / (2 * a);
  const Eigen::Vector3d hit = c + lambda * d;
  ASSERT_GT(hit.y(), 0);
  ASSERT_LT(hit.y(), 1800);
  const Eigen::Vector3d normal = Eigen::Vector3d(hit.x(), 0, hit.z()) / 250.0;

  CompositorOptions options = no_shadow();
  options.shading.colour = cv::Vec3b(60, 110, 200);
  options.shading.ambient = 0.25;
  const cv::Mat frame = textured_frame();
  const std::vector<Eigen::Vector3d> lights = {
      {0, 0, 1}, {1, 0, 1}, {-1, 0, 1}, {0, 1, 0}, {2, 1, 3}};
  std::vector<double> greens;
  for (const Eigen::Vector3d& light : lights) {
    options.shading.light_direction = light;
    const CompositeLayers layers = Compositor(camera, options).composite(frame, kCharacter);
    ASSERT_EQ(layers.character_mask.at<unsigned char>(pixel), 255);
    const double lambert = std::max(0.0, normal.dot(light.normalized()));
    const double intensity = 0.25 + 0.75 * lambert;
    const cv::Vec3b got = layers.image.at<cv::Vec3b>(pixel);
    // ±1: 8-bit rounding, and the renderer's normals are single precision.
    for (int ch = 0; ch < 3; ++ch)
      EXPECT_NEAR(got[ch], options.shading.colour[ch] * intensity, 1.0) << light.transpose();
    greens.push_back(got[1]);
  }
  // Light straight from above a vertical surface leaves only the ambient term.
  EXPECT_NEAR(greens[3], 110 * 0.25, 1.0);
  EXPECT_GT(greens[0], greens[1]);
}

TEST(Compositor, RejectsBadOptionsAndImages) {
  const Camera camera = level_camera();
  CompositorOptions bad;
  bad.shadow_opacity = 1.5;
  bad.shadow_softness_px = -1;
  try {
    Compositor compositor(camera, bad);
    FAIL() << "accepted bad options";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("opacity"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("softness"), std::string::npos) << e.what();
  }
  bad.shadow_circle_points = 3;
  bad.ground_height_mm = std::nan("");
  bad.shading.ambient = 2.0;
  bad.shading.light_direction = Eigen::Vector3d(0, 0, 0);
  const std::vector<std::string> problems = bad.problems();
  ASSERT_EQ(problems.size(), 6u);
  const char* fields[] = {"shadow opacity", "shadow softness", "shadow circle points",
                          "ground height",  "ambient",         "light direction"};
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_EQ(problems[i].rfind(std::string(fields[i]) + " must be", 0), 0u) << problems[i];
  CompositorOptions below;
  below.shading.light_direction = Eigen::Vector3d(0, -1, 1);
  ASSERT_EQ(below.problems().size(), 1u);
  EXPECT_EQ(below.problems()[0].rfind("light direction must come from above the ground", 0), 0u);
  EXPECT_THROW(Compositor(camera, below), InvalidArgument);
  below.shadow_opacity = 0.0;  // no shadow: a light from below is fine
  EXPECT_NO_THROW(Compositor(camera, below));

  const Compositor compositor(camera);
  const cv::Mat small(100, 100, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THROW(compositor.composite(small, kCharacter), DimensionError);
  const cv::Mat grey(kHeight, kWidth, CV_8U, cv::Scalar::all(0));
  EXPECT_THROW(compositor.composite(grey, kCharacter), InvalidArgument);
  const cv::Mat mask(kHeight, kWidth + 1, CV_8U, cv::Scalar::all(0));
  EXPECT_THROW(compositor.composite(textured_frame(), kCharacter, kNearPerson, mask),
               DimensionError);
  Camera broken = camera;
  broken.K(0, 0) = std::nan("");
  EXPECT_THROW(Compositor{broken}, InvalidArgument);
}

// The live loop keeps one CompositeLayers: a second frame through it gives the same result as
// a fresh one (nothing of the first frame leaks into the second).
TEST(Compositor, ReusedLayersGiveTheSameResultAsFreshOnes) {
  const Camera camera = high_camera();
  CompositorOptions options;
  options.shading.light_direction = Eigen::Vector3d(1, 2, 0);
  const Compositor compositor(camera, options);
  const cv::Mat frame = textured_frame();
  CompositeLayers reused;
  compositor.composite(frame, kCharacter, kNearPerson, cv::Mat(), reused);
  const std::vector<TruncatedCone> moved = {cylinder({-600, 0, 300}, 1600, 200)};
  compositor.composite(frame, moved, {}, cv::Mat(), reused);
  const CompositeLayers fresh = compositor.composite(frame, moved);
  EXPECT_EQ(count_differences(reused.image, fresh.image), 0);
  EXPECT_EQ(count_differences(reused.shadow, fresh.shadow), 0);
  EXPECT_EQ(count_differences(reused.character_mask, fresh.character_mask), 0);
  EXPECT_EQ(count(reused.occluded), 0);
}

}  // namespace
}  // namespace duet
