// Putting a mocap trial into a camera's world (thesis §5.3.6 synthetic frames; docs/cli.md §Demo):
// the transform that stands a clip's person on a chosen ground spot with a chosen heading, shared
// by `duet synth --place` and `duet demo`.
#pragma once
#include "duet/io/clip_ops.hpp"
#include "duet/io/motion_clip.hpp"

namespace duet::cli {

/// normalising_transform(clip) (root at frame 0 over the origin, facing +Z), then a turn by
/// `heading_deg` about +Y and a move to ground position (x_mm, z_mm); heights are kept:
/// x' = R_turn (R_norm x + t_norm) + (x_mm, 0, z_mm).
SceneTransform placement(const MotionClip& clip, double x_mm, double z_mm, double heading_deg);

}  // namespace duet::cli
