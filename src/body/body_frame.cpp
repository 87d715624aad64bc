#include "duet/body/body_frame.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "duet/io/error.hpp"

namespace duet {

CoordinateFrame parse_coordinate_frame(const std::string& name) {
  if (name == "room") return CoordinateFrame::Room;
  if (name == "body") return CoordinateFrame::Body;
  throw InvalidArgument(fmt::format("pose frame must be 'room' or 'body', got '{}'", name));
}

std::string to_string(CoordinateFrame coordinates) {
  return coordinates == CoordinateFrame::Room ? "room" : "body";
}

namespace {
SceneTransform one_instant_transform(const MotionClip& a, Eigen::Index t,
                                     const BodyFrameSpec& spec) {
  const MotionClip one = slice_frames(a, t, 1);
  if (spec.root.empty() && spec.left.empty() && spec.right.empty())
    return normalising_transform(one);
  return normalising_transform(one, spec.root, spec.left, spec.right);
}
}  // namespace

SceneTransform body_from_room(const MotionClip& a, Eigen::Index t, const BodyFrameSpec& spec) {
  if (spec.heading_frames < 1)
    throw InvalidArgument(
        fmt::format("body frame: heading_frames must be ≥ 1, got {}", spec.heading_frames));
  const SceneTransform current = one_instant_transform(a, t, spec);
  if (spec.heading_frames == 1) return current;
  // Each transform is a turn about Y by −heading, so its inverse maps +Z to that frame's facing.
  Eigen::Vector3d facing = Eigen::Vector3d::Zero();
  for (Eigen::Index f = std::max<Eigen::Index>(0, t - spec.heading_frames + 1); f <= t; ++f)
    facing += one_instant_transform(a, f, spec).rotation.transpose().col(2);
  if (std::hypot(facing.x(), facing.z()) < 1e-9)
    throw NumericalError(fmt::format(
        "body frame: A's facing directions over frames {}..{} cancel out; no mean heading",
        std::max<Eigen::Index>(0, t - spec.heading_frames + 1), t));
  const double heading = std::atan2(facing.x(), facing.z());
  // The root on the ground, from this frame's transform (translation = −(R root) on x, z).
  Eigen::Vector3d root_ground = -(current.rotation.transpose() * current.translation_mm);
  root_ground.y() = 0.0;
  SceneTransform out;
  out.rotation = Eigen::AngleAxisd(-heading, Eigen::Vector3d::UnitY()).toRotationMatrix();
  out.translation_mm = -(out.rotation * root_ground);
  out.translation_mm.y() = 0.0;
  return out;
}

Eigen::VectorXd transformed_pose(const Eigen::Ref<const Eigen::VectorXd>& pose,
                                 const SceneTransform& transform) {
  Eigen::VectorXd out(pose.size());
  for (Eigen::Index p = 0; p + 2 < pose.size(); p += 3)
    out.segment<3>(p) = transform.rotation * pose.segment<3>(p) + transform.translation_mm;
  return out;
}

}  // namespace duet
