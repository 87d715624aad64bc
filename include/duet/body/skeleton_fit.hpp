// Inverse kinematics onto a skeleton: the joint angles (and root translation) of a given skeleton
// whose forward kinematics reproduce target joint positions, so generated motion can be exported
// as BVH for an animation package (docs/body.md §Inverse kinematics).
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "duet/io/motion_clip.hpp"
#include "duet/io/skeleton.hpp"

namespace duet {

/// Options of fit_skeleton.
///
/// Per frame the fit minimises, over every channel value θ of the frame,
///   Σ_p w_p ‖FK_p(θ) − target_p‖²  +  Σ_rot (s_r Δθ)²  +  Σ_trans (s_t Δτ)²
/// where p runs over the target points that name a joint of the skeleton and are finite in this
/// frame (mm), Δθ is a rotation channel's change from the previous frame's solution (degrees) and
/// Δτ a translation channel's change (mm). The regulariser holds still what no target sees
/// (fingers, end sites, the twist of a straight limb) and picks one answer among equivalent ones.
struct SkeletonFitOptions {
  /// w_p by point name; points not listed weigh 1; 0 leaves a point out. Every name must be a
  /// matched target point.
  std::map<std::string, double> point_weights;
  /// s_r: mm of residual per degree of change from the previous frame.
  double rotation_smoothness_mm_per_degree = 0.1;
  /// s_t: mm of residual per mm of translation change from the previous frame.
  double translation_smoothness = 0.1;
  /// Start of the first frame: Skeleton::channel_count() values (file units, degrees). Empty:
  /// the rest pose (every channel 0) with the root turned and moved by a rigid least-squares
  /// (Kabsch/Umeyama) fit of the rest pose to the first frame's targets, so a person facing away
  /// from the rest pose's direction does not start the solver 180° off.
  Eigen::VectorXd initial_channels;
  /// Levenberg–Marquardt limits per frame: function evaluations, and the relative tolerance on
  /// the step and on the cost reduction.
  int max_evaluations = 400;
  double tolerance = 1e-10;
  /// After a frame's solve, up to this many more solves anchored at its answer while the
  /// frame's RMS residual (weighted, mm) is above refine_above_rms_mm; the first solved frame
  /// always gets them (its anchor is only a guess). Each pass shrinks the regulariser's pull
  /// toward the previous frame by the factor s²/(J² + s²); channels no target sees stay put.
  int refinement_passes = 2;
  double refine_above_rms_mm = 0.01;

  /// Every problem that the options alone show ("weight of point 'Elbow' must be ≥ 0, got -1"):
  /// point weights finite and ≥ 0, both smoothness factors finite and positive,
  /// max_evaluations ≥ 1, tolerance > 0, refinement_passes ≥ 0, refine_above_rms_mm ≥ 0,
  /// initial channels finite. What depends on the skeleton and the targets (names, the channel
  /// count) fit_skeleton checks.
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "skeleton fit options: …" listing every problem.
  void validate() const;
};

/// What the fit achieved, measured by running forward_kinematics on the result.
/// Per-frame vectors have targets.frames() entries.
struct SkeletonFitReport {
  std::vector<std::string> matched_points;  ///< target points that are joints of the skeleton
  std::vector<std::string> ignored_points;  ///< target points the skeleton has no joint for
  /// RMS over the frame's used points (matched, weight > 0, finite) of ‖FK − target‖, mm;
  /// NaN for a frame with no usable target (it keeps the previous frame's pose).
  Eigen::VectorXd rms_mm;
  Eigen::VectorXi points_used;  ///< usable target points per frame
  Eigen::VectorXi iterations;   ///< Levenberg–Marquardt iterations per frame
  double mean_rms_mm = 0.0;     ///< mean of rms_mm over frames with targets
  double max_rms_mm = 0.0;
  double max_point_error_mm = 0.0;  ///< largest single point's distance over all frames
  int frames_without_targets = 0;
};

/// Fits `skeleton` (lengths in its source units, mm_per_unit mm each) to `targets` (positions in
/// mm, point names as the skeleton's joints — End Sites as "<parent>_End" — NaN where missing)
/// frame by frame, each frame warm-started from the previous one's solution. Returns the joint
/// motion at targets.fps in the skeleton's units and channel layout; `report`, when given,
/// receives the measured residuals.
///
/// Throws InvalidArgument naming `targets_name` when no target point names a joint (listing
/// some of each), for a bad weight or option, or initial_channels of the wrong length;
/// NumericalError naming the frame if the solver leaves non-finite values.
SkeletalMotion fit_skeleton(const Skeleton& skeleton, double mm_per_unit, const MotionClip& targets,
                            const SkeletonFitOptions& options = {},
                            SkeletonFitReport* report = nullptr,
                            const std::string& targets_name = "targets");

}  // namespace duet
