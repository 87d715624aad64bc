#include "duet/vision/camera_rig.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>

#include "duet/io/error.hpp"

namespace duet {

Camera look_at_camera(int width, int height, double focal_px, const Eigen::Vector3d& centre_mm,
                      const Eigen::Vector3d& target_mm) {
  if (width <= 0 || height <= 0 || !(focal_px > 0.0)) {
    throw InvalidArgument("look-at camera: width, height and focal length must be positive");
  }
  const Eigen::Vector3d forward = (target_mm - centre_mm).normalized();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  if (!forward.allFinite() || forward.cross(up).norm() < 1e-6) {
    throw InvalidArgument("look-at camera: the view direction must not be vertical");
  }
  // OpenCV's camera axes: x right, y down, z forward.
  const Eigen::Vector3d right = forward.cross(up).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Camera camera;
  camera.width = width;
  camera.height = height;
  camera.K << focal_px, 0.0, 0.5 * (width - 1), 0.0, focal_px, 0.5 * (height - 1), 0.0, 0.0, 1.0;
  camera.R.row(0) = right.transpose();
  camera.R.row(1) = down.transpose();
  camera.R.row(2) = forward.transpose();
  camera.t = -camera.R * centre_mm;
  return camera;
}

Camera cropped_camera(const Camera& camera, const cv::Rect& crop) {
  if (crop.width <= 0 || crop.height <= 0 || crop.x < 0 || crop.y < 0 ||
      crop.x + crop.width > camera.width || crop.y + crop.height > camera.height) {
    throw InvalidArgument(fmt::format(
        "camera crop {}x{} at ({}, {}): expected a non-empty rectangle inside the {}x{} image",
        crop.width, crop.height, crop.x, crop.y, camera.width, camera.height));
  }
  Camera out = camera;
  out.width = crop.width;
  out.height = crop.height;
  // Distortion acts on normalised coordinates before K, so a crop only shifts K's centre.
  out.K(0, 2) -= crop.x;
  out.K(1, 2) -= crop.y;
  return out;
}

}  // namespace duet
