#include "scene.hpp"

#include <cmath>
#include <numbers>

namespace duet::cli {

SceneTransform placement(const MotionClip& clip, double x_mm, double z_mm, double heading_deg) {
  const SceneTransform normalise = normalising_transform(clip);
  const double heading = heading_deg * std::numbers::pi / 180.0;
  Eigen::Matrix3d turn;
  turn << std::cos(heading), 0, std::sin(heading), 0, 1, 0, -std::sin(heading), 0,
      std::cos(heading);
  SceneTransform result;
  result.rotation = turn * normalise.rotation;
  result.translation_mm = turn * normalise.translation_mm + Eigen::Vector3d(x_mm, 0, z_mm);
  return result;
}

}  // namespace duet::cli
