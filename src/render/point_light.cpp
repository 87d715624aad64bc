// Point-light rendering and framing (thesis §6.7): see point_light.hpp.
#include "duet/render/point_light.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "duet/io/error.hpp"

namespace duet {

std::vector<std::string> PointLightStyle::problems() const {
  if (!(radius_px > 0.0) || !std::isfinite(radius_px))
    return {fmt::format("radius must be a positive number of pixels, got {}", radius_px)};
  return {};
}

void PointLightStyle::validate() const { throw_problems("point-light style", problems()); }

cv::Mat render_point_light(const Camera& camera, const std::vector<Eigen::Matrix3Xd>& people,
                           const PointLightStyle& style) {
  style.validate();
  validate(camera, "point-light camera");
  cv::Mat image(camera.height, camera.width, CV_8UC3,
                cv::Scalar(style.background[0], style.background[1], style.background[2]));
  // cv::circle takes integer coordinates with `shift` fractional bits: 4 bits place the centre
  // to 1/16 pixel, so the disc sits where the projection says rather than on the pixel grid.
  constexpr int kShift = 4;
  constexpr double kScale = 1 << kShift;
  // OpenCV's anti-aliased disc reaches half a pixel beyond its radius (measured: radius 5 covers
  // 96.5 px², π·5.5² = 95.0), so it is asked for half a pixel less to cover π r².
  const double drawn_radius =
      style.antialias ? std::max(0.5, style.radius_px - 0.5) : style.radius_px;
  const int radius = std::max(1, static_cast<int>(std::lround(drawn_radius * kScale)));
  const int line = style.antialias ? cv::LINE_AA : cv::LINE_8;
  // OpenCV's pixel centres are at integer coordinates, as Camera::project's are (K's principal
  // point in pixels), so no half-pixel offset is needed.
  for (std::size_t k = 0; k < people.size(); ++k) {
    const cv::Vec3b c = k == 0 ? style.colour_a : style.colour_b;
    const cv::Scalar colour(c[0], c[1], c[2]);
    const Eigen::Matrix3Xd& points = people[k];
    for (Eigen::Index p = 0; p < points.cols(); ++p) {
      const Eigen::Vector3d x = points.col(p);
      if (!x.allFinite() || !(camera.depth(x) > 0.0)) continue;
      const Eigen::Vector2d pixel = camera.project(x);
      if (!pixel.allFinite()) continue;
      // Far outside the image the fixed-point coordinates would overflow; such a disc is not
      // visible anyway.
      const double reach = style.radius_px + 1.0;
      if (pixel.x() < -reach || pixel.y() < -reach || pixel.x() > camera.width + reach ||
          pixel.y() > camera.height + reach)
        continue;
      cv::circle(image,
                 cv::Point(static_cast<int>(std::lround(pixel.x() * kScale)),
                           static_cast<int>(std::lround(pixel.y() * kScale))),
                 radius, colour, cv::FILLED, line, kShift);
    }
  }
  return image;
}

Eigen::Matrix3Xd frame_points(const MotionClip& clip, Eigen::Index frame) {
  Eigen::Matrix3Xd points(3, clip.points());
  for (Eigen::Index p = 0; p < clip.points(); ++p) points.col(p) = clip.point(frame, p);
  return points;
}

Camera framing_camera(const std::vector<const MotionClip*>& clips, int width, int height,
                      double margin) {
  if (width <= 0 || height <= 0)
    throw InvalidArgument(
        fmt::format("framing camera: size must be positive, got {}×{}", width, height));
  if (!(margin >= 0.0 && margin < 1.0))
    throw InvalidArgument(fmt::format("framing camera: margin must be in [0, 1), got {}", margin));
  // Every finite point, and each clip's mean position.
  std::vector<Eigen::Vector3d> all;
  std::vector<Eigen::Vector3d> means;
  for (const MotionClip* clip : clips) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    long count = 0;
    for (Eigen::Index f = 0; f < clip->frames(); ++f) {
      for (Eigen::Index p = 0; p < clip->points(); ++p) {
        const Eigen::Vector3d x = clip->point(f, p);
        if (!x.allFinite()) continue;
        all.push_back(x);
        sum += x;
        ++count;
      }
    }
    if (count > 0) means.push_back(sum / static_cast<double>(count));
  }
  if (all.empty()) throw InvalidArgument("framing camera: the clips have no finite point");

  Eigen::Vector3d low = all.front(), high = all.front();
  for (const auto& x : all) {
    low = low.cwiseMin(x);
    high = high.cwiseMax(x);
  }
  const Eigen::Vector3d centre = 0.5 * (low + high);
  const double extent = std::max((high - low).maxCoeff(), 500.0);  // a lone still point: 0.5 m

  // Look along the horizontal perpendicular of the line between the first and last clip.
  Eigen::Vector3d forward(0, 0, -1);
  if (means.size() >= 2) {
    Eigen::Vector3d across = means.back() - means.front();
    across.y() = 0.0;
    if (across.norm() > 1.0) {
      across.normalize();
      forward = Eigen::Vector3d(-across.z(), 0.0, across.x());  // across turned 90° about Y
    }
  }
  const Eigen::Vector3d eye = centre - 3.0 * extent * forward;
  // OpenCV camera axes: x right, y down, z forward; rows of R are those axes in world terms.
  const Eigen::Vector3d down(0, -1, 0);
  const Eigen::Vector3d right = down.cross(forward);
  Camera camera;
  camera.width = width;
  camera.height = height;
  camera.R.row(0) = right.transpose();
  camera.R.row(1) = down.transpose();
  camera.R.row(2) = forward.transpose();
  camera.t = -camera.R * eye;

  // The focal length that fits the widest normalised coordinate inside (1 − margin) of the
  // half-width and half-height.
  double max_x = 1e-9, max_y = 1e-9;
  for (const auto& x : all) {
    const Eigen::Vector3d c = camera.to_camera(x);
    max_x = std::max(max_x, std::abs(c.x() / c.z()));
    max_y = std::max(max_y, std::abs(c.y() / c.z()));
  }
  const double f = (1.0 - margin) * std::min(0.5 * width / max_x, 0.5 * height / max_y);
  camera.K << f, 0, 0.5 * (width - 1), 0, f, 0.5 * (height - 1), 0, 0, 1;
  return camera;
}

}  // namespace duet
