// Preparing a clip that was read for a model: dropping the first frames (or an added rest pose
// that a converter put before the capture), filling gaps and resampling — the one path every
// command that trains, scores or answers takes (docs/io.md §Clip preparation).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "duet/io/clip_ops.hpp"
#include "duet/io/motion_clip.hpp"

namespace duet {

/// How an added rest pose at frame 0 is recognised. The CMU BVH conversion puts a T-pose in
/// front of every capture (frame 0: the skeleton's zero angles, arms straight out); it is not
/// motion, and one such frame among 600 pulls a learned prior far off.
///
/// Frame 0 is a rest pose when both hold:
/// 1. it is far from frame 1: the mean point displacement from frame 0 to 1 (mm) is at least
///    `jump_ratio` times the median of the clip's other frame-to-frame displacements (frames
///    1 → 2, 2 → 3, …; the median is untouched by a few spikes), and at least `min_jump_mm`
///    (a still clip's median is near zero, where any noise is many times it);
/// 2. both arms are out: for each side, the shoulder → wrist vector is within
///    `max_arm_elevation_deg` of horizontal, within `max_arm_off_line_deg` (on the ground plane)
///    of the outward shoulder line (other shoulder → this shoulder), and at least
///    `min_arm_to_shoulder_width` times the distance between the shoulders long (a straight
///    arm, not a folded one).
/// Y is up (MotionClip). Shoulders and wrists are found by name (CMU BVH, CMU ASF, Bandai Namco
/// BVH, hhi); a clip without them, or with one of them missing at frame 0, has no rest pose.
struct RestPoseOptions {
  double jump_ratio = 10.0;
  double min_jump_mm = 40.0;
  double max_arm_elevation_deg = 25.0;
  double max_arm_off_line_deg = 35.0;
  double min_arm_to_shoulder_width = 1.2;
  /// Every problem ("jump_ratio must be > 1, got 0.5"): jump_ratio > 1, min_jump_mm ≥ 0,
  /// max_arm_elevation_deg in (0, 90], max_arm_off_line_deg in (0, 180],
  /// min_arm_to_shoulder_width ≥ 0.
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "rest pose: …" listing every problem.
  void validate() const;
};

/// What the rest-pose test measured on frame 0 (NaN where it could not be measured).
struct RestPoseEvidence {
  bool is_rest_pose = false;
  double jump_mm = 0.0;          ///< mean point displacement frame 0 → 1
  double typical_step_mm = 0.0;  ///< median of the later frame-to-frame displacements
  bool far_from_next = false;    ///< condition 1
  bool arms_found = false;       ///< shoulders and wrists known by name and present at frame 0
  bool arms_out = false;         ///< condition 2
  double left_arm_elevation_deg = 0.0;
  double right_arm_elevation_deg = 0.0;
};

/// Applies the test above to frame 0 of `clip` (any NaN point is left out of the distances).
/// A clip of fewer than 3 frames has no rest pose. InvalidArgument for bad options.
RestPoseEvidence examine_first_frame(const MotionClip& clip, const RestPoseOptions& options = {});

/// How a read clip is prepared. Defaults are what `duet` does.
struct ClipPreparationOptions {
  /// Frames dropped from the start before anything else, exactly as many as given. Not set:
  /// frame 0 is dropped only when it is an added rest pose (and `keep_rest_pose` is false).
  std::optional<Eigen::Index> drop_first;
  /// Keep an added rest pose at frame 0 (no detection).
  bool keep_rest_pose = false;
  RestPoseOptions rest_pose;
  /// Fill gaps by interpolation (clip_ops.hpp fill_gaps); false leaves NaN where they are.
  bool fill_gaps = true;
  /// Resample to this rate (frames per second); not set: keep the file's rate.
  std::optional<double> fps;
  /// Every problem: drop_first ≥ 0 when set, fps finite and > 0 when set, and those of
  /// `rest_pose` prefixed "rest_pose: ".
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "clip preparation: …" listing every problem.
  void validate() const;
};

/// A prepared clip and what was done to it. `warnings` name the clip; a dropped rest pose's
/// warning comes first.
struct PreparedClip {
  MotionClip clip;
  Eigen::Index dropped_first = 0;  ///< source frames dropped from the start
  bool rest_pose_dropped = false;  ///< frame 0 was dropped as (or beside) an added rest pose
  RestPoseEvidence rest_pose;      ///< measured when the detection ran
  GapReport gaps;                  ///< what was filled (empty when fill_gaps is false)
  std::vector<std::string> warnings;
};

/// Drops the first frames (or a detected rest pose), fills gaps and resamples. `name` (a file
/// name) starts every warning and error. Throws InvalidArgument for invalid options or when
/// drop_first leaves no frame, NumericalError for a point missing in every frame.
PreparedClip prepare_motion_clip(MotionClip clip, const std::string& name,
                                 const ClipPreparationOptions& options = {});

/// The same for clips recorded together, frame i of each at one instant (the two people of a
/// pair): when any has an added rest pose, frame 0 of every one is dropped, so they stay
/// aligned. `names` has one entry per clip.
std::vector<PreparedClip> prepare_aligned_clips(std::vector<MotionClip> clips,
                                                const std::vector<std::string>& names,
                                                const ClipPreparationOptions& options = {});

}  // namespace duet
