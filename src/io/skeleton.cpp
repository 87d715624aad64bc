#include "duet/io/skeleton.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "duet/io/error.hpp"

namespace duet {
namespace {

constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

// What FK needs of one joint, resolved once per call so the per-frame loop does no look-ups,
// no allocation and no branching on channel names beyond one switch per channel.
struct PreparedJoint {
  int parent = -1;
  int first_channel = 0;
  int channel_count = 0;
  const Channel* channels = nullptr;
  Eigen::Vector3d offset;
  bool has_axis = false;  // a non-identity ASF bone frame
  Eigen::Matrix3d axis;
};

std::vector<PreparedJoint> prepare(const SkeletalMotion& motion) {
  const auto& joints = motion.skeleton.joints;
  if (motion.channel_values.cols() != motion.skeleton.channel_count()) {
    throw DimensionError("skeletal motion: channel columns", motion.skeleton.channel_count(),
                         motion.channel_values.cols());
  }
  std::vector<PreparedJoint> prepared(joints.size());
  int column = 0;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const Joint& joint = joints[j];
    if (joint.parent < -1 || joint.parent >= static_cast<int>(j)) {
      throw InvalidArgument(fmt::format(
          "skeleton: joint '{}' (index {}) has parent {}; parents must precede children",
          joint.name, j, joint.parent));
    }
    PreparedJoint& p = prepared[j];
    p.parent = joint.parent;
    p.first_channel = column;
    p.channel_count = static_cast<int>(joint.channels.size());
    p.channels = joint.channels.data();
    p.offset = joint.offset;
    p.has_axis = !joint.axis.isIdentity(0.0);
    p.axis = joint.axis;
    column += p.channel_count;
  }
  return prepared;
}

// Right-multiplies r by the elementary rotation of `angle_deg` about one axis, touching only
// the two columns that change (cheaper than a general 3×3 product).
inline void rotate_columns(Eigen::Matrix3d& r, int a, int b, double angle_deg) {
  const double angle = angle_deg * kRadiansPerDegree;
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  const Eigen::Vector3d col_a = r.col(a);
  const Eigen::Vector3d col_b = r.col(b);
  r.col(a) = c * col_a + s * col_b;
  r.col(b) = c * col_b - s * col_a;
}

// The one FK kernel: world rotation and position (source units) of every joint at one frame.
// `value(c)` returns channel c of the frame. Rotations are right-multiplied in listed order,
// so "Zrotation Yrotation Xrotation" gives Rz·Ry·Rx.
template <typename Value>
void pose_frame(const std::vector<PreparedJoint>& joints, const Value& value,
                Eigen::Matrix3d* world_rotation, Eigen::Vector3d* world_position) {
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const PreparedJoint& joint = joints[j];
    Eigen::Vector3d translation = joint.offset;
    Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
    for (int k = 0; k < joint.channel_count; ++k) {
      const double v = value(joint.first_channel + k);
      switch (joint.channels[k]) {
        case Channel::Xposition:
          translation.x() += v;
          break;
        case Channel::Yposition:
          translation.y() += v;
          break;
        case Channel::Zposition:
          translation.z() += v;
          break;
        // Rx = [1 0 0; 0 c -s; 0 s c]: columns y, z mix.
        case Channel::Xrotation:
          rotate_columns(local, 1, 2, v);
          break;
        case Channel::Yrotation:
          rotate_columns(local, 2, 0, v);
          break;
        case Channel::Zrotation:
          rotate_columns(local, 0, 1, v);
          break;
      }
    }
    if (joint.has_axis) local = joint.axis * local * joint.axis.transpose();
    if (joint.parent < 0) {
      world_rotation[j] = local;
      world_position[j] = translation;
    } else {
      const auto parent = static_cast<std::size_t>(joint.parent);
      world_position[j] = world_position[parent] + world_rotation[parent] * translation;
      world_rotation[j] = world_rotation[parent] * local;
    }
  }
}

}  // namespace

const char* channel_name(Channel c) {
  switch (c) {
    case Channel::Xposition:
      return "Xposition";
    case Channel::Yposition:
      return "Yposition";
    case Channel::Zposition:
      return "Zposition";
    case Channel::Xrotation:
      return "Xrotation";
    case Channel::Yrotation:
      return "Yrotation";
    case Channel::Zrotation:
      return "Zrotation";
  }
  return "?";
}

int Skeleton::channel_count() const {
  int count = 0;
  for (const Joint& joint : joints) count += static_cast<int>(joint.channels.size());
  return count;
}

std::vector<int> Skeleton::channel_offsets() const {
  std::vector<int> offsets;
  offsets.reserve(joints.size());
  int column = 0;
  for (const Joint& joint : joints) {
    offsets.push_back(column);
    column += static_cast<int>(joint.channels.size());
  }
  return offsets;
}

int Skeleton::index_of(const std::string& name) const {
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].name == name) return static_cast<int>(j);
  }
  return -1;
}

std::vector<Eigen::Isometry3d> joint_transforms(const SkeletalMotion& motion, Eigen::Index frame) {
  const std::vector<PreparedJoint> joints = prepare(motion);
  if (frame < 0 || frame >= motion.channel_values.rows()) {
    throw InvalidArgument(fmt::format("joint_transforms: frame {} outside [0, {})", frame,
                                      motion.channel_values.rows()));
  }
  std::vector<Eigen::Matrix3d> rotation(joints.size());
  std::vector<Eigen::Vector3d> position(joints.size());
  const auto values = motion.channel_values.row(frame);
  pose_frame(
      joints, [&](int c) { return values(c); }, rotation.data(), position.data());

  std::vector<Eigen::Isometry3d> transforms(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    transforms[j].setIdentity();
    transforms[j].linear() = rotation[j];
    transforms[j].translation() = position[j];
  }
  return transforms;
}

MotionClip forward_kinematics(const SkeletalMotion& motion) {
  const std::vector<PreparedJoint> joints = prepare(motion);
  if (!(motion.mm_per_unit > 0.0) || !std::isfinite(motion.mm_per_unit)) {
    throw InvalidArgument(fmt::format("forward_kinematics: mm_per_unit must be positive, got {}",
                                      motion.mm_per_unit));
  }
  if (!(motion.fps > 0.0) || !std::isfinite(motion.fps)) {
    throw InvalidArgument(
        fmt::format("forward_kinematics: fps must be positive, got {}", motion.fps));
  }
  MotionClip clip;
  clip.fps = motion.fps;
  clip.point_names.reserve(joints.size());
  for (const Joint& joint : motion.skeleton.joints) clip.point_names.push_back(joint.name);

  const Eigen::Index frames = motion.channel_values.rows();
  const auto points = static_cast<Eigen::Index>(joints.size());
  clip.positions_mm.resize(frames, 3 * points);
  std::vector<Eigen::Matrix3d> rotation(joints.size());
  std::vector<Eigen::Vector3d> position(joints.size());
  const double* values = motion.channel_values.data();
  double* out = clip.positions_mm.data();
  for (Eigen::Index f = 0; f < frames; ++f) {
    // Both matrices are column-major: entry (f, c) sits at c·frames + f.
    pose_frame(
        joints, [&](int c) { return values[static_cast<Eigen::Index>(c) * frames + f]; },
        rotation.data(), position.data());
    for (Eigen::Index p = 0; p < points; ++p) {
      const Eigen::Vector3d& x = position[static_cast<std::size_t>(p)];
      out[(3 * p) * frames + f] = x.x() * motion.mm_per_unit;
      out[(3 * p + 1) * frames + f] = x.y() * motion.mm_per_unit;
      out[(3 * p + 2) * frames + f] = x.z() * motion.mm_per_unit;
    }
  }
  return clip;
}

}  // namespace duet
