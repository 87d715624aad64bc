#include "duet/render/cone_projection.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace duet {

namespace {
// An end disc must lie wholly in front of this camera depth (mm) for the cone to be drawn:
// the weak-perspective ellipse is meaningless for a disc that crosses the camera plane.
constexpr double kNearPlaneMm = 1.0;
}  // namespace

Eigen::Vector2d ProjectedCone::ellipse_point(int end, double angle) const {
  return centre_px[end] +
         radius_px[end] * (aspect * std::cos(angle) * axis_dir + std::sin(angle) * across);
}

ProjectedCone project_cone(const Camera& camera, const TruncatedCone& cone) {
  ProjectedCone p;
  p.segment = cone.segment;
  const Eigen::Vector3d ca = camera.to_camera(cone.a_mm);
  const Eigen::Vector3d cb = camera.to_camera(cone.b_mm);
  // Written negated so that NaN coordinates also make the cone invisible.
  if (!(ca.z() - cone.radius_a_mm > kNearPlaneMm && cb.z() - cone.radius_b_mm > kNearPlaneMm))
    return p;
  p.visible = true;
  p.centre_px[0] = camera.project(cone.a_mm);
  p.centre_px[1] = camera.project(cone.b_mm);
  p.depth_mm = {ca.z(), cb.z()};
  const double focal_px = 0.5 * (camera.K(0, 0) + camera.K(1, 1));
  p.radius_px = {cone.radius_a_mm * focal_px / ca.z(), cone.radius_b_mm * focal_px / cb.z()};

  const Eigen::Vector3d axis = cb - ca;
  const Eigen::Vector3d middle = 0.5 * (ca + cb);
  const double axis_norm = axis.norm();
  p.aspect = axis_norm > 0.0
                 ? std::min(1.0, std::abs(axis.dot(middle)) / (axis_norm * middle.norm()))
                 : 1.0;

  const Eigen::Vector2d image_axis = p.centre_px[1] - p.centre_px[0];
  const double length_px = image_axis.norm();
  if (length_px > 1e-9) {
    p.axis_dir = image_axis / length_px;
    p.across = Eigen::Vector2d(-p.axis_dir.y(), p.axis_dir.x());
  }
  const double radius_difference = p.radius_px[0] - p.radius_px[1];
  // In coordinates scaled by 1/c along the axis both ellipses are circles at distance
  // length/c; one circle holds the other when that distance is at most the radius difference.
  if (length_px <= p.aspect * std::abs(radius_difference) || length_px <= 1e-9) {
    p.contained = true;
    p.outer_end = p.radius_px[0] >= p.radius_px[1] ? 0 : 1;
    return p;
  }
  const double sin_beta = std::clamp(p.aspect * radius_difference / length_px, -1.0, 1.0);
  p.tangent_angle = std::asin(sin_beta);
  const double cos_beta = std::cos(p.tangent_angle);
  for (int end = 0; end < 2; ++end) {
    const Eigen::Vector2d along = p.radius_px[end] * p.aspect * sin_beta * p.axis_dir;
    const Eigen::Vector2d side = p.radius_px[end] * cos_beta * p.across;
    p.side_plus[end] = p.centre_px[end] + along + side;
    p.side_minus[end] = p.centre_px[end] + along - side;
  }
  return p;
}

void append_outline(const ProjectedCone& projected, int points_per_arc,
                    std::vector<cv::Point2f>& polygon) {
  if (!projected.visible) return;
  const int n = std::max(2, points_per_arc);
  const auto push = [&](int end, double angle) {
    const Eigen::Vector2d q = projected.ellipse_point(end, angle);
    polygon.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
  };
  if (projected.contained) {
    const int total = 2 * n;
    for (int i = 0; i < total; ++i) push(projected.outer_end, 2.0 * std::numbers::pi * i / total);
    return;
  }
  // The "+" tangent point sits at θ0 = π/2 − β on both ellipses. End b's outer arc runs from
  // θ0 down through 0 to −θ0; end a's from −θ0 down through −π to −(π + θ0) ≡ θ0.
  const double theta0 = 0.5 * std::numbers::pi - projected.tangent_angle;
  for (int i = 0; i < n; ++i) push(1, theta0 - 2.0 * theta0 * i / (n - 1));
  const double span_a = 2.0 * std::numbers::pi - 2.0 * theta0;
  for (int i = 0; i < n; ++i) push(0, -theta0 - span_a * i / (n - 1));
}

}  // namespace duet
