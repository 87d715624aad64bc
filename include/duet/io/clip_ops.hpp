// Plain functions on MotionClip: resampling, gap filling, scene normalisation, selection
// (docs/io.md §Clip preparation).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "duet/io/motion_clip.hpp"

namespace duet {

/// Resamples to target_fps by linear interpolation in time (frame 0 kept at t = 0; the last
/// output frame is the last whose time is within the source's span). Throws InvalidArgument
/// for a non-positive rate or an empty clip.
MotionClip resample(const MotionClip& clip, double target_fps);

/// One run of missing values of one point, frames [first, last] inclusive.
struct Gap {
  std::string point;
  Eigen::Index first_frame = 0;
  Eigen::Index last_frame = 0;
  bool at_edge =
      false;  ///< touches the start or end: held from the nearest value, not interpolated
};
struct GapReport {
  std::vector<Gap> gaps;
  Eigen::Index filled_samples = 0;  ///< point-frames filled
  bool empty() const { return gaps.empty(); }
};

/// Finds the gaps (any NaN/inf coordinate makes the point missing at that frame).
GapReport find_gaps(const MotionClip& clip);
/// Fills every gap by linear interpolation between the nearest present frames (edges held),
/// as the thesis did by hand (§4.2). Throws NumericalError for a point missing in every frame.
GapReport fill_gaps(MotionClip& clip);

/// A rigid motion of the scene: rotation about the vertical (Y) axis, then a translation.
/// x' = rotation · x + translation_mm.
struct SceneTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();
  SceneTransform inverse() const;
};

/// The transform that puts the root of `clip` at frame 0 on the origin (ground height kept)
/// facing +Z. `root` names the root point, `left`/`right` two points across the body (hips or
/// shoulders) whose perpendicular on the ground is the facing direction.
SceneTransform normalising_transform(const MotionClip& clip, const std::string& root,
                                     const std::string& left, const std::string& right);
/// The root point and two points across the body, by name.
struct BodyAxes {
  std::string root, left, right;
};
/// The first known set (CMU BVH Hips/LeftUpLeg/RightUpLeg, Bandai Namco BVH Hips/UpperLeg_L/
/// UpperLeg_R, CMU ASF, body vertices, hhi
/// torso/shoulders) whose three points are all in `point_names`; none: nullopt.
std::optional<BodyAxes> known_body_axes(const std::vector<std::string>& point_names);
/// Chooses root/left/right from the point names it knows (CMU BVH, Bandai Namco BVH, CMU ASF,
/// hhi, body vertices).
SceneTransform normalising_transform(const MotionClip& clip);

MotionClip transformed(const MotionClip& clip, const SceneTransform& transform);

/// Keeps frames [first, first + count) (count < 0: to the end).
MotionClip slice_frames(const MotionClip& clip, Eigen::Index first, Eigen::Index count = -1);

/// The points `names`, in that order, as a new clip (same frames and rate): what a model reads
/// of a clip. Throws InvalidArgument naming `source` and the first point the clip lacks
/// ("the model's point 3 of 31").
MotionClip select_points(const MotionClip& clip, const std::vector<std::string>& names,
                         const std::string& source);

}  // namespace duet
