// Measuring the tracker on synthetic frames (SPEC §5 "Synthetic frames", thesis §5.3.6): a
// held-out mocap clip is rendered through a known camera (exact ray-cast silhouettes and shaded
// frames), tracked from its true first frame, and scored per frame by the mean 3D distance over
// the 20 body vertices (MPJPE, mm). `duet eval track` is a thin front end to this.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "duet/io/motion_clip.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/track/body_tracker.hpp"
#include "duet/vision/camera.hpp"

namespace duet {

/// The camera `duet eval track` uses when none is given: 320 × 240, focal length 300 px, no
/// distortion, its centre 4 m (horizontally) from the mean ground position of the clip's root
/// over all frames, at 1.5 m height, on the side 45° to the left of the person's facing at frame
/// 0 (an oblique view: front-on, depth and left/right are more ambiguous), aimed at the mean root
/// position at 0.9 m height. `clip` holds world poses in mm with a mappable point set.
/// `width_px` other than 320 scales the image and the focal length together (same view, finer
/// pixels); it must be a positive multiple of 4.
Camera default_evaluation_camera(const MotionClip& clip, int width_px = 320);

/// How synthetic frames are made and tracked.
struct SyntheticTrackingOptions {
  /// Silhouette noise (add_silhouette_noise): per-pixel flip probability, then blur (px).
  double noise_flip_probability = 0.0;
  double noise_blur_sigma_px = 0.0;
  std::uint64_t noise_seed = 1;
  /// Track at most this many frames (0: all).
  long max_frames = 0;
  /// Edges from the shaded frame (true) or from the silhouette alone (false).
  bool edges_from_shaded_frame = true;
  ObservationOptions observation;
};

/// Per-frame results. Layout: error_mm(f) is frame f's MPJPE over the vertices present in both
/// estimate and truth; the vertex clips have body_vertex_names() points at the clip's rate.
struct TrackingEvaluation {
  Eigen::VectorXd error_mm;
  double mean_error_mm = 0.0;
  double median_error_mm = 0.0;
  MotionClip truth_vertices;
  MotionClip estimated_vertices;
  /// Where the error comes from, per frame (NaN where the pelvis is missing):
  /// `floor_error_mm` the MPJPE of the state nearest the truth (BodyTracker::state_from_pose):
  /// what the eigenspace and body size can express at best, the error no search can beat;
  /// `root_error_mm` the pelvis's 3D distance; `pose_error_mm` the MPJPE after moving the
  /// estimate so its pelvis sits on the true one (the pose alone).
  Eigen::VectorXd floor_error_mm;
  Eigen::VectorXd root_error_mm;
  Eigen::VectorXd pose_error_mm;
  /// The image energy of the estimate and of the floor state on the same observation. Where
  /// the estimate's is lower, the energy prefers a wrong body (the likelihood is at fault);
  /// where it is higher, the search missed a better one.
  Eigen::VectorXd estimate_energy;
  Eigen::VectorXd floor_energy;
  long evaluations = 0;           ///< energy evaluations over all frames
  double seconds_tracking = 0.0;  ///< wall time inside BodyTracker::track (for evaluations/s)
};

/// Called after every frame with (frames done, frames in all).
using TrackingProgress = std::function<void(long done, long total)>;

/// Renders `clip` (world poses, mm, at the model's rate, with the model's points in its order)
/// through `camera` with the tracker's body size, starts the tracker at the true frame 0
/// (BodyTracker::state_from_pose) and tracks every frame, frame 0 included. Throws
/// InvalidArgument when the clip's points differ from the model's, DimensionError for an empty
/// clip.
TrackingEvaluation evaluate_tracking(const MotionClip& clip, const Camera& camera,
                                     const MotionModel& model,
                                     const BodyTrackerOptions& tracker_options,
                                     const SyntheticTrackingOptions& options,
                                     const TrackingProgress& progress = {});

/// Median of the finite values (NaN if none); the mean likewise.
double finite_median(const Eigen::Ref<const Eigen::VectorXd>& values);
double finite_mean(const Eigen::Ref<const Eigen::VectorXd>& values);

}  // namespace duet
