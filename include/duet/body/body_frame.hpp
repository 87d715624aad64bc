// A person's body frame (docs/body.md; thesis §6.2 works in room coordinates): the coordinate
// frame a pose is expressed in, and the transform from the room to a person's body frame at one
// instant — root on the vertical axis (height kept), facing +Z, turned about the vertical only.
// The motion model's poses (the tracker's prior) and the pair model's relative poses both use it.
#pragma once

#include <Eigen/Core>
#include <string>

#include "duet/io/clip_ops.hpp"
#include "duet/io/motion_clip.hpp"

namespace duet {

/// The coordinate frame of a model's poses. Room: the clips' own world frame (after any scene
/// normalisation the caller did). Body: every pose moved into a body frame — for a motion model
/// its own person's at that instant (the pose without its ground position and heading, which the
/// tracker's state adds back); for a pair model person A's at that instant, for both people.
enum class CoordinateFrame { Room, Body };
/// "room" | "body"; InvalidArgument otherwise.
CoordinateFrame parse_coordinate_frame(const std::string& name);
/// "room" | "body".
std::string to_string(CoordinateFrame coordinates);

/// A's root point and two points across A's body that define its heading (as
/// normalising_transform). All empty: chosen from the point names clip_ops knows.
/// `heading_frames` (≥ 1): the heading is the mean facing direction (unit vectors on the ground,
/// summed) over this instant and the `heading_frames − 1` before it — causal, so streaming and
/// batch agree. 1 is the thesis's per-frame heading; more steadies a heading taken from points
/// that twist or are mis-tracked (hhi's shoulders swing by 5–23° s.d. within one handshake, which
/// throws a partner 1 m away sideways by 100–400 mm). Cost: heading_frames one-instant transforms
/// per frame (a stream keeps that many of A's frames).
struct BodyFrameSpec {
  std::string root, left, right;
  int heading_frames = 1;
};

/// The transform taking room coordinates to A's body frame at row `t` of `a`: the root at `t` on
/// the vertical axis, the heading averaged over rows [t − heading_frames + 1, t] (those that
/// exist). Throws InvalidArgument (unknown points, heading_frames < 1) or NumericalError (points
/// missing or aligned).
SceneTransform body_from_room(const MotionClip& a, Eigen::Index t, const BodyFrameSpec& spec);
/// Applies a transform to one pose vector (3P, mm).
Eigen::VectorXd transformed_pose(const Eigen::Ref<const Eigen::VectorXd>& pose,
                                 const SceneTransform& transform);

}  // namespace duet
