// Skeletons and joint-angle motion (BVH, ASF/AMC) and the forward kinematics that turns them
// into joint positions (docs/io.md: from a skeleton format the points are the joint positions).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "duet/io/motion_clip.hpp"

namespace duet {

/// One degree of freedom of a joint, in the order the file lists them.
enum class Channel { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

const char* channel_name(Channel c);  ///< "Xposition", …, as BVH spells them.

/// A joint of a skeleton. The local transform of a joint at a frame is
///   T(offset + translation channels) · axis · R(rotation channels, in listed order) · axisᵀ
/// where R multiplies the elementary rotations left to right in the order the channels are
/// listed (BVH's convention; ASF's `order` is mapped to the same), angles in degrees.
/// `axis` is ASF's fixed bone frame (identity for BVH). An End Site is a joint with no
/// channels and end_site = true, named "<parent>_End".
struct Joint {
  std::string name;
  int parent = -1;  ///< index into Skeleton::joints; -1 for the root; parents precede children
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< from the parent, in source units
  std::vector<Channel> channels;
  Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();
  bool end_site = false;
};

/// A hierarchy of joints in file (depth-first) order.
struct Skeleton {
  std::vector<Joint> joints;
  int channel_count() const;
  /// Index of the first channel of joint j in a frame row.
  std::vector<int> channel_offsets() const;
  int index_of(const std::string& name) const;  ///< -1 if absent
};

/// Joint-angle motion: one row a frame, Skeleton::channel_count() columns, in the file's
/// channel order; translations in source units, rotations in degrees.
struct SkeletalMotion {
  Skeleton skeleton;
  double fps = 120.0;
  Eigen::MatrixXd channel_values;
  double mm_per_unit = 1.0;  ///< source length unit, in millimetres
};

/// World transforms of every joint at one frame (source units), parents first.
std::vector<Eigen::Isometry3d> joint_transforms(const SkeletalMotion& motion, Eigen::Index frame);

/// Joint positions in millimetres for every frame; the points are every joint (End Sites
/// included, as "<parent>_End") in hierarchy order.
MotionClip forward_kinematics(const SkeletalMotion& motion);

}  // namespace duet
