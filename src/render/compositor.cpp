// The compositor (docs/render.md §Compositing): shadow, shaded character, occlusion by the real
// person.
#include "duet/render/compositor.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>

#include "duet/io/error.hpp"

namespace duet {

namespace {

// A shadow point closer to the camera plane than this (mm) is treated as behind the camera: its
// projection would be unbounded.
constexpr double kNearPlaneMm = 1.0;

void check_image(const cv::Mat& image, const Camera& camera, int type, const char* what) {
  if (image.rows != camera.height)
    throw DimensionError(fmt::format("compositor: {} rows (the camera's height)", what),
                         camera.height, image.rows);
  if (image.cols != camera.width)
    throw DimensionError(fmt::format("compositor: {} columns (the camera's width)", what),
                         camera.width, image.cols);
  if (image.type() != type)
    throw InvalidArgument(fmt::format("compositor: {} must be {}", what,
                                      type == CV_8UC3 ? "8-bit BGR (CV_8UC3)" : "8-bit (CV_8U)"));
}

}  // namespace

std::vector<std::string> CompositorOptions::problems() const {
  std::vector<std::string> out;
  if (!(shadow_opacity >= 0.0 && shadow_opacity <= 1.0))
    out.push_back(fmt::format("shadow opacity must be in [0, 1], got {}", shadow_opacity));
  if (!(shadow_softness_px >= 0.0 && std::isfinite(shadow_softness_px)))
    out.push_back(
        fmt::format("shadow softness must be a finite ≥ 0 px, got {}", shadow_softness_px));
  if (shadow_circle_points < 4)
    out.push_back(fmt::format("shadow circle points must be ≥ 4, got {}", shadow_circle_points));
  if (!std::isfinite(ground_height_mm))
    out.push_back(fmt::format("ground height must be finite, got {}", ground_height_mm));
  if (!(shading.ambient >= 0.0 && shading.ambient <= 1.0))
    out.push_back(fmt::format("ambient must be in [0, 1], got {}", shading.ambient));
  const Eigen::Vector3d& light = shading.light_direction;
  const std::string light_text = fmt::format("({}, {}, {})", light.x(), light.y(), light.z());
  if (!light.allFinite() || !(light.norm() > 0.0)) {
    out.push_back("light direction must be a finite non-zero vector, got " + light_text);
  } else if (shadow_opacity > 0.0 && !(light.y() > 1e-6 * light.norm())) {
    // Light from the horizon or below casts no shadow on the ground (it would be infinitely
    // long), so it is refused rather than silently dropped.
    out.push_back(
        "light direction must come from above the ground (y > 0) for a ground shadow "
        "(or set the shadow opacity to 0), got " +
        light_text);
  }
  return out;
}

void CompositorOptions::validate() const { throw_problems("compositor", problems()); }

Compositor::Compositor(const Camera& camera, CompositorOptions options) : renderer_(camera) {
  set_options(options);
}

void Compositor::set_options(const CompositorOptions& options) {
  options.validate();
  options_ = options;
  light_ = options_.shading.light_direction.normalized();
}

Eigen::Vector3d Compositor::ground_shadow_of(const Eigen::Vector3d& point_mm) const {
  return point_mm - ((point_mm.y() - options_.ground_height_mm) / light_.y()) * light_;
}

void Compositor::shadow_footprint(std::span<const TruncatedCone> character,
                                  cv::Mat& footprint) const {
  const Camera& camera = renderer_.camera();
  footprint.create(camera.height, camera.width, CV_8U);
  footprint.setTo(0);
  if (!(light_.y() > 0.0)) return;
  const int n = options_.shadow_circle_points;
  Eigen::Matrix3Xd ground(3, 2 * n);
  Eigen::Matrix2Xd pixels(2, 2 * n);
  std::vector<cv::Point2f> points;
  std::vector<cv::Point2f> hull;
  std::vector<cv::Point> fixed_point;
  constexpr int kShift = 4;  // sub-pixel vertices: 1/16 px
  for (const auto& cone : character) {
    // The shadow of a solid truncated cone under parallel light is the convex hull of the
    // shadows of its two end discs: projection along L is affine and the cone is their hull.
    const Eigen::Vector3d axis = cone.b_mm - cone.a_mm;
    const Eigen::Vector3d unit_axis =
        axis.norm() > 0.0 ? Eigen::Vector3d(axis.normalized()) : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d helper =
        std::abs(unit_axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d u = unit_axis.cross(helper).normalized();
    const Eigen::Vector3d v = unit_axis.cross(u);
    bool usable = cone.a_mm.allFinite() && cone.b_mm.allFinite();
    for (int end = 0; end < 2 && usable; ++end) {
      const Eigen::Vector3d& centre = end == 0 ? cone.a_mm : cone.b_mm;
      const double radius = end == 0 ? cone.radius_a_mm : cone.radius_b_mm;
      for (int k = 0; k < n; ++k) {
        const double angle = 2.0 * std::numbers::pi * k / n;
        const Eigen::Vector3d p = centre + radius * (std::cos(angle) * u + std::sin(angle) * v);
        const Eigen::Vector3d g = ground_shadow_of(p);
        // A footprint crossing the camera's plane has no bounded image; such a cone (a shadow
        // reaching behind the camera) is left out rather than drawn wrongly.
        if (!(camera.depth(g) > kNearPlaneMm)) {
          usable = false;
          break;
        }
        ground.col(end * n + k) = g;
      }
    }
    if (!usable) continue;
    camera.project(ground, pixels);
    if (!pixels.allFinite()) continue;
    points.clear();
    for (int k = 0; k < 2 * n; ++k)
      points.emplace_back(static_cast<float>(pixels(0, k)), static_cast<float>(pixels(1, k)));
    cv::convexHull(points, hull);
    fixed_point.clear();
    for (const auto& q : hull) {
      // Far outside the image the fixed-point coordinates would overflow; clamping keeps the
      // visible part of the polygon (a convex polygon clipped to a box far outside the image
      // covers the same pixels inside it).
      const float x = std::clamp(q.x, -4.0f * camera.width, 5.0f * camera.width);
      const float y = std::clamp(q.y, -4.0f * camera.height, 5.0f * camera.height);
      fixed_point.emplace_back(cvRound(x * (1 << kShift)), cvRound(y * (1 << kShift)));
    }
    cv::fillConvexPoly(footprint, fixed_point, cv::Scalar(255), cv::LINE_8, kShift);
  }
}

void Compositor::composite(const cv::Mat& frame, std::span<const TruncatedCone> character,
                           std::span<const TruncatedCone> person, const cv::Mat& person_mask,
                           CompositeLayers& out) const {
  const Camera& camera = renderer_.camera();
  check_image(frame, camera, CV_8UC3, "frame");
  if (!person_mask.empty()) check_image(person_mask, camera, CV_8U, "person mask");
  const int width = camera.width, height = camera.height;

  // The real person: depth from the tracked body, region from the silhouette when given.
  if (!person.empty()) {
    out.person = renderer_.cast(person);
  } else {
    out.person.mask.create(height, width, CV_8U);
    out.person.mask.setTo(0);
    out.person.depth.create(height, width, CV_32F);
    out.person.depth.setTo(std::numeric_limits<float>::infinity());
    out.person.label.create(height, width, CV_16S);
    out.person.label.setTo(-1);
  }
  if (!person_mask.empty()) {
    cv::compare(person_mask, 127, out.person_region, cv::CMP_GT);
  } else {
    out.person.mask.copyTo(out.person_region);
  }

  // The shadow, darkening the frame where it falls on the ground (not on the person).
  frame.copyTo(out.image);
  if (options_.shadow_opacity > 0.0 && !character.empty()) {
    shadow_footprint(character, out.shadow);
    if (options_.shadow_softness_px > 0.0) {
      const cv::Rect box = cv::boundingRect(out.shadow);
      if (box.area() > 0) {
        // The blur spreads the footprint by about 4σ; blurring only that box (zeros around it
        // outside) gives the same image as blurring the whole frame, for a fraction of the cost.
        const int margin = static_cast<int>(std::ceil(4.0 * options_.shadow_softness_px)) + 1;
        const cv::Rect grown = cv::Rect(box.x - margin, box.y - margin, box.width + 2 * margin,
                                        box.height + 2 * margin) &
                               cv::Rect(0, 0, width, height);
        cv::Mat roi = out.shadow(grown);
        cv::GaussianBlur(roi, roi, cv::Size(0, 0), options_.shadow_softness_px, 0.0,
                         cv::BORDER_CONSTANT);
      }
    }
    out.shadow.setTo(0, out.person_region);
    const double scale = options_.shadow_opacity / 255.0;
    for (int row = 0; row < height; ++row) {
      const auto* coverage = out.shadow.ptr<unsigned char>(row);
      auto* pixel = out.image.ptr<cv::Vec3b>(row);
      for (int col = 0; col < width; ++col) {
        if (coverage[col] == 0) continue;
        const double keep = 1.0 - scale * coverage[col];
        for (int ch = 0; ch < 3; ++ch)
          pixel[col][ch] = cv::saturate_cast<unsigned char>(pixel[col][ch] * keep);
      }
    }
  } else {
    out.shadow.create(height, width, CV_8U);
    out.shadow.setTo(0);
  }

  // The character over its shadow, then the real person's pixels wherever they are in front.
  out.character = renderer_.shade(character, options_.shading, out.image);
  out.image = out.character.colour;
  out.character.colour = cv::Mat();
  out.character_mask.create(height, width, CV_8U);
  out.occluded.create(height, width, CV_8U);
  for (int row = 0; row < height; ++row) {
    const auto* character_hit = out.character.mask.ptr<unsigned char>(row);
    const auto* character_depth = out.character.depth.ptr<float>(row);
    const auto* person_depth = out.person.depth.ptr<float>(row);
    const auto* region = out.person_region.ptr<unsigned char>(row);
    const auto* real = frame.ptr<cv::Vec3b>(row);
    auto* pixel = out.image.ptr<cv::Vec3b>(row);
    auto* drawn = out.character_mask.ptr<unsigned char>(row);
    auto* hidden = out.occluded.ptr<unsigned char>(row);
    for (int col = 0; col < width; ++col) {
      const bool occluded =
          character_hit[col] != 0 && region[col] != 0 && person_depth[col] < character_depth[col];
      if (occluded) pixel[col] = real[col];
      hidden[col] = occluded ? 255 : 0;
      drawn[col] = character_hit[col] != 0 && !occluded ? 255 : 0;
    }
  }
}

CompositeLayers Compositor::composite(const cv::Mat& frame,
                                      std::span<const TruncatedCone> character,
                                      std::span<const TruncatedCone> person,
                                      const cv::Mat& person_mask) const {
  CompositeLayers out;
  composite(frame, character, person, person_mask, out);
  return out;
}

}  // namespace duet
