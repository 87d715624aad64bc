// Measuring the tracker on synthetic frames (thesis §5.3.6; docs/track.md §Evaluation): a
// held-out mocap clip is given a body that is not the tracker's (stature, limb lengths, cone
// radii), rendered through a known camera (exact ray-cast silhouettes and shaded frames),
// tracked from a start found in the frames themselves (or, as the thesis, from its true first
// frame), and scored per frame by the mean 3D distance over the 20 body vertices (MPJPE, mm).
// `duet eval track` is a thin front end to this.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "duet/io/motion_clip.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/track/automatic_start.hpp"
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

/// Where the evaluation camera stands, relative to the clip as default_evaluation_camera:
/// `azimuth_deg` from the person's facing at frame 0 (turning about +Y; 45 the default oblique
/// view, 90 side-on), `distance_mm` horizontally from the mean root, `height_mm` of the camera
/// centre, aimed at the mean root at `aim_height_mm`.
struct EvaluationView {
  double azimuth_deg = 45.0;
  double distance_mm = 4000.0;
  double height_mm = 1500.0;
  double aim_height_mm = 900.0;
};
/// The camera of `view` (320 × 240 scaled by width_px / 320 as above; f = 300 px × that).
Camera evaluation_camera(const MotionClip& clip, const EvaluationView& view, int width_px = 320);

/// A body other than the tracker's, applied to the truth's 20 vertices. Per frame: each arm's
/// bones (shoulder → elbow → wrist → hand) × `arm_scale` from the shoulder, each leg's (hip →
/// knee → ankle → toe) × `leg_scale` from the hip, the whole body moved up or down so its lowest
/// foot vertex keeps its height; then every point scaled about the first frame's pelvis on the
/// floor so the head top's height at frame 0 is `stature_mm` (0: no stature change). The cones
/// are default_body_size(stature) with segment s's radii × `radius_scale[s]`.
struct BodyVariation {
  double stature_mm = 0.0;
  double leg_scale = 1.0;
  double arm_scale = 1.0;
  std::array<double, kBodySegmentCount> radius_scale = [] {
    std::array<double, kBodySegmentCount> ones{};
    ones.fill(1.0);
    return ones;
  }();
  /// True for the tracker's own body (no change to lengths or radii).
  bool is_identity() const;
  /// Every problem: a stature negative or not finite (0 keeps the clip's), a scale ≤ 0 or not
  /// finite.
  std::vector<std::string> problems() const;
};

/// A seeded body: stature uniform in [stature_min_mm, stature_max_mm], leg and arm scale each
/// uniform in 1 ± limb_range, each segment's radius scale uniform in 1 ± radius_range.
struct BodyVariationRanges {
  double stature_min_mm = 1550.0;
  double stature_max_mm = 1950.0;
  double limb_range = 0.10;
  double radius_range = 0.25;
};
BodyVariation random_body_variation(std::uint64_t seed, const BodyVariationRanges& ranges = {});

/// `vertex_clip` (body_vertex_names() points, world mm, floor y = 0) with `variation` applied.
/// Throws InvalidArgument when a needed vertex is missing.
MotionClip vary_body(const MotionClip& vertex_clip, const BodyVariation& variation);
/// The cones' radii of the varied body (`base` for the identity).
BodySize varied_body_size(const BodySize& base, const BodyVariation& variation);

/// One row of the benchmark: a body (the tracker's own, or random_body_variation(body_seed)),
/// a camera view and silhouette noise.
struct TrackingCondition {
  std::string name;
  bool own_body = false;
  std::uint64_t body_seed = 0;
  EvaluationView view;
  double noise_flip_probability = 0.0;
  /// The body of this row.
  BodyVariation body() const;
};

/// The benchmark's rows, fixed (chosen before any result was seen; seeds 1–5): the tracker's
/// own body at the default oblique view; other bodies at that view, side-on from a near-
/// horizontal camera (1.0 m high, 5 m), from high up (3 m, 6 m, 30° off the facing), from
/// behind on one side (−120°, 2 m high, 4.5 m), and at the default view with 2 % flip noise.
std::vector<TrackingCondition> standard_tracking_conditions();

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
  /// The person's body (the identity: the tracker's own, as the thesis).
  BodyVariation body;
  /// Start from the state nearest the true first frame (the thesis's setting: it measures
  /// following, not finding) instead of automatic_start on the first rendered frames.
  bool start_from_truth = false;
  AutomaticStartOptions start;
  /// Every problem, each starting with its field: the flip probability outside [0, 1], a blur
  /// negative or not finite, max_frames < 0, the body's ("body: …"), the observation's and (when
  /// used) the start's.
  std::vector<std::string> problems() const;
  void validate() const;  ///< throws InvalidArgument listing every problem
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
  /// `floor_error_mm` the MPJPE of the state nearest the truth (BodyTracker::fit_state from
  /// state_from_pose of the unvaried pose):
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
  /// The start the tracker was given (automatic_start's, or the state nearest the truth).
  BodyState start;
  bool heading_from_motion = false;
  long evaluations = 0;           ///< energy evaluations over all frames
  double seconds_tracking = 0.0;  ///< wall time inside BodyTracker::track (for evaluations/s)
};

/// Called after every frame with (frames done, frames in all).
using TrackingProgress = std::function<void(long done, long total)>;

/// Renders `clip` (world poses, mm, at the model's rate, with the model's points in its order)
/// with `options.body` through `camera`, starts the tracker (automatic_start on the first
/// frames, or the state nearest the truth's frame 0) and tracks every frame, frame 0 included.
/// Throws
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
