// Tracking a person's 3D pose in single-camera video (thesis §5.2–5.3; docs/track.md): the body
// model's particle state, its image energy from edges and silhouette, the HMM motion prior, and
// the per-frame annealed search. Built on the generic AnnealedParticleFilter.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "duet/body/body_model.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/render/body_cones.hpp"
#include "duet/render/cone_projection.hpp"
#include "duet/track/annealed_particle_filter.hpp"
#include "duet/vision/camera.hpp"

namespace duet {

/// The image evidence of one frame, both CV_32F in [0, 1] of the camera's size: `edges` a
/// smoothed gradient-magnitude map, `silhouette` a smoothed foreground mask.
/// `foreground_points`: pixel centres spread evenly (row-major stride) over the foreground of
/// the unsmoothed mask, for the coverage term (the share of the person the model explains).
/// `foot_px`: the person's foot pixel (silhouette_foot_pixel of the mask's pixels within 1 px of
/// its 5 × 5 median: no isolated flips) where it can be trusted (foot_pixel_is_reliable), for
/// the foot term; nullopt leaves the term out that frame.
struct TrackingObservation {
  cv::Mat edges;
  cv::Mat silhouette;
  std::vector<cv::Point2f> foreground_points;
  std::optional<Eigen::Vector2d> foot_px;
};

struct ObservationOptions {
  double edge_blur_sigma_px = 2.0;
  double silhouette_blur_sigma_px = 2.0;
  int coverage_samples = 160;  ///< at most this many foreground_points (0: no coverage term)
  bool locate_foot = true;     ///< false: foot_px stays empty (no foot term)
  /// The rectangle the silhouette was cut to (px; empty: none): a foot at its edge is not
  /// trusted (foot_pixel_is_reliable).
  cv::Rect region;
  /// Every problem: a blur sigma negative or not finite, negative coverage samples.
  std::vector<std::string> problems() const;
};

/// Builds the observation from a colour or grey frame (may be empty: the edges then come from
/// the silhouette's own boundary) and a foreground mask (CV_8U, non-zero = person). The
/// gradient magnitude is scaled so its 99th percentile inside the image is 1, then clipped.
TrackingObservation make_observation(const cv::Mat& frame, const cv::Mat& silhouette_mask,
                                     const ObservationOptions& options = {});

/// A particle's meaning. Ground position (x, z) and height offset in mm, heading in radians
/// about +Y (0 = facing +Z, the body frame's facing), the person's size against the model's
/// (every body-frame length and every cone radius × `scale`: a 1.9 m person tracked with a
/// 1.75 m model is 1.086), the k PCA coefficients of the pose in the body frame, and the HMM
/// state.
struct BodyState {
  double x_mm = 0.0;
  double z_mm = 0.0;
  double height_mm = 0.0;
  double heading_rad = 0.0;
  double scale = 1.0;
  Eigen::VectorXd coefficients;
  int hmm_state = -1;
};

struct BodyTrackerOptions {
  AnnealingOptions annealing;         ///< thesis: 10 layers × 256 particles
  int edge_samples_per_segment = 12;  ///< points along each projected cone's sides
  int interior_samples_per_segment = 12;
  double edge_weight = 1.0;    ///< Σ_edge's factor in the energy
  double region_weight = 1.0;  ///< Σ_region's factor
  /// (beyond) Factor of the coverage term: the fraction of the observation's foreground_points
  /// that fall in no projected cone. Σ_edge and Σ_region only ask that the model lie on the
  /// person, so from one camera a body moved away along the viewing ray (smaller, still inside
  /// the silhouette) costs nothing and the track drifts in depth; this term asks the reverse.
  /// 0 gives the thesis's weight exactly.
  double coverage_weight = 1.0;
  /// Factor of the HMM state's −log-density (Mahalanobis² / 2) in the energy; 0 = no prior term
  /// (the default, beyond the thesis: the HMM still moves the particles through predict()). The
  /// states are fitted to a few dozen training frames each and are far narrower than a new
  /// performance of the same motion (some axes 12–30 units against the 134–311 the eigenspace
  /// spans), so a held-out pose lies 10+ σ from every state (Mahalanobis² 300–660 at the bottom of
  /// the demo's squat) and even a weight of 0.002 lets the term outweigh the image: the track keeps
  /// a standing state's pose and slides it away from the camera instead (docs/track.md §Energy).
  double prior_weight = 0.0;
  /// Between frames the coefficients move this fraction of the way to the successor state's
  /// mean (the HMM prior, docs/track.md §Motion prior); 0 switches the pull off.
  double prior_pull = 0.3;
  bool use_hmm_prior = true;  ///< false: no successor-state draws, no pull, no prior term
  /// (beyond) Factor of a ground-contact term: ((lowest foot vertex's height − its height
  /// in the initial state) / 100 mm)². A standing or walking person keeps a foot on the floor;
  /// with the height so tied down, the image row of the feet fixes the depth along the ray,
  /// the axis one camera sees worst. 0.1 measured best over the held-out CMU trials and the
  /// demo (docs/track.md §Energy); 0 = the thesis's energy. Not for jumps.
  double ground_weight = 0.1;
  /// (beyond) Factor of the foot term, ρ(Δ / foot_scale_mm): Δ is how far (mm, along the
  /// floor in the direction the camera sees the foot) the floor point seen through the lowest
  /// point of the body's projected outline lies behind the floor point seen through the
  /// silhouette's foot pixel (TrackingObservation::foot_px). With a calibrated camera and a
  /// foot on the floor, that pixel fixes the person's depth along the viewing ray, the axis the
  /// silhouette's outline fixes worst (and only through the size, which the state also holds).
  /// Both sides are the same construction on the same camera — the lowest image point of a
  /// silhouette, its ray on the floor — so a lifted foot, the cone radius under the ankle and a
  /// near-horizontal view bias both alike. Only the depth: across the view, which foot is
  /// lowest is ambiguous while both are down (the silhouette's pixel lies between them), and
  /// the outline fixes that axis anyway. ρ is Huber's (u² for |u| ≤ 1, 2|u| − 1 beyond),
  /// held at its value at foot_cap_mm beyond it: an occluded foot or a shadow costs a bounded
  /// amount. 0 (the default) switches the term off. On clean silhouettes
  /// kCleanSilhouetteFootWeight was best among 0, 0.05, 0.1, 0.2, 0.3 by the mean error of the
  /// mismatched-body benchmark's rows on CMU trials neither in the prior's training set nor in
  /// the held-out table (20_04, 21_04; 60 frames, 4 seeds; README). On real footage
  /// (background-subtracted vtest.avi, the persons of gt-dev.txt) every weight tried made the
  /// track worse (the first 40 frames 0.40 → 0.59–0.63 m), so it is off unless asked for.
  static constexpr double kCleanSilhouetteFootWeight = 0.2;
  double foot_weight = 0.0;
  double foot_scale_mm = 100.0;   ///< Huber's δ
  double foot_cap_mm = 500.0;     ///< |Δ| beyond this costs as much as this
  double sigma_ground_mm = 60.0;  ///< diffusion at the first layer
  /// (beyond the thesis) Constant-velocity prediction of the ground position: before each
  /// frame's search every particle moves by this gain times the person's recent ground step
  /// (the mean of the last estimates' steps, halved each frame: v ← (v + step) / 2), at most
  /// max_ground_speed_mm_s / the model's fps. The thesis's dynamics are the HMM prior on the
  /// pose alone, so a walker's 190 mm a frame at 7 frames/s is left to the diffusion
  /// (sigma_ground_mm). 0 switches it off; 1 is a full constant-velocity step.
  double ground_velocity_gain = 0.0;
  /// The prediction starts only this long (s) after the start, and the step it uses is averaged
  /// from then on: the first frames' estimates settle the start's position, and their steps are
  /// the start's errors, not the walk.
  double ground_velocity_delay_s = 0.0;
  double max_ground_speed_mm_s = 3000.0;
  double sigma_height_mm = 10.0;
  double sigma_heading_rad = 0.15;
  /// (beyond) Diffusion of the size at the first layer. A person's size does not change,
  /// but the start only guesses it from the silhouette's height, so the filter refines it
  /// slowly; kept in [min_scale, max_scale]. 0 holds the size at the start's.
  double sigma_scale = 0.01;
  double min_scale = 0.7;
  double max_scale = 1.4;
  double sigma_coefficients = 0.4;  ///< × √λ_i of each kept PCA component
  BodySize body_size = default_body_size();
  /// Every problem, the annealing filter's with them ("layers must be …", "edge weight must
  /// be …").
  std::vector<std::string> problems() const;
  void validate() const;  ///< throws InvalidArgument listing every problem
};

/// One tracked frame.
struct TrackedFrame {
  BodyState state;
  Eigen::VectorXd pose_mm;       ///< the model's full point set in world mm (3P)
  BodyVertexMatrix vertices_mm;  ///< the 20 body vertices (NaN where the mapping lacks one)
  AnnealingReport report;
};

/// Tracks one person. Invariants: the motion model's poses are in the body frame
/// (CoordinateFrame::Body) and its points map to body vertices (find_vertex_mapping).
class BodyTracker {
 public:
  /// Throws InvalidArgument (bad options, a room-frame model, points with no vertex mapping).
  BodyTracker(const Camera& camera, MotionModel model, BodyTrackerOptions options);
  ~BodyTracker();
  BodyTracker(const BodyTracker&) = delete;
  BodyTracker& operator=(const BodyTracker&) = delete;

  /// Starts the particles around a known state.
  void initialise(const BodyState& start);
  /// A starting state from a silhouette: its largest blob's foot point on the ground gives (x,
  /// z) and, of 8 headings tried with the most probable state's mean pose, the one of lowest
  /// energy is kept. Throws NumericalError when the mask is empty.
  BodyState state_from_silhouette(const TrackingObservation& observation) const;
  /// The state whose pose is nearest to a world pose (projection onto the eigenspace after
  /// removing its ground position and heading) — for starting from a known first frame.
  BodyState state_from_pose(const Eigen::Ref<const Eigen::VectorXd>& world_pose_mm) const;
  /// The state whose vertices are nearest (least squares over the vertices present in both) to
  /// `target_mm` (world mm, NaN columns skipped): alternately the coefficients for a fixed
  /// placement (linear) and the ground position, height and heading for fixed coefficients (a
  /// rotation about +Y and a translation, Procrustes), `iterations` times from `initial`. For
  /// a body the model was not built with, where state_from_pose has no pose vector to project.
  BodyState fit_state(const BodyVertexMatrix& target_mm, const BodyState& initial,
                      int iterations = 8) const;

  /// Runs the annealed search on one frame.
  TrackedFrame track(const TrackingObservation& observation);

  /// The world pose (3P, mm) and vertices of a state.
  Eigen::VectorXd world_pose(const BodyState& state) const;
  BodyVertexMatrix world_vertices(const BodyState& state) const;
  /// The energy of one state on an observation (what the particles are weighed by).
  double energy(const BodyState& state, const TrackingObservation& observation) const;
  /// The foot term's Δ (mm; positive: the body stands farther from the camera than the
  /// silhouette's foot says), nullopt when the observation has no foot pixel or its ray misses
  /// the floor. A body whose outline's lowest ray misses the floor gets +foot_cap_mm.
  std::optional<double> foot_offset_mm(const BodyState& state,
                                       const TrackingObservation& observation) const;

  const MotionModel& model() const { return model_; }
  const Camera& camera() const { return camera_; }
  const BodyTrackerOptions& options() const { return options_; }

 private:
  class Model;
  // The silhouette's foot on the floor, worked out once a frame for the foot term.
  struct FootReference {
    Eigen::Vector2d undistort_px;     // added to a pixel near the foot: its undistorted position
    double depth_mm = 0.0;            // camera z of the foot's floor point
    double depth_per_floor_mm = 1.0;  // camera z gained per mm along the floor, away
  };
  std::optional<FootReference> foot_reference(const TrackingObservation& observation) const;
  double foot_offset_of(const std::vector<ProjectedCone>& projected,
                        const FootReference& foot) const;
  double energy_of(const BodyState& state, const TrackingObservation& observation,
                   const FootReference* foot) const;
  void vertices_into(const BodyState& state, BodyVertexMatrix& vertices) const;
  double lowest_foot_mm(const BodyVertexMatrix& vertices) const;

 public:
  /// The cones' radii of a person `scale` times the model's size (options().body_size for 1;
  /// otherwise written into `scratch`, which is returned).
  const BodySize& scaled_body_size(double scale, BodySize& scratch) const;

 private:
  Camera camera_;
  MotionModel model_;
  BodyTrackerOptions options_;
  Eigen::MatrixXd vertex_weights_;  // 20 × P: vertex v = Σ_p W(v, p) · point p
  // The mapping folded into the eigenspace, body frame: flat 3×20 vertices (column-major,
  // x y z per vertex) = vertex_mean_ + vertex_basis_ · coefficients.
  Eigen::Matrix<double, 3 * kBodyVertexCount, 1> vertex_mean_;
  Eigen::Matrix<double, 3 * kBodyVertexCount, Eigen::Dynamic> vertex_basis_;
  std::array<bool, kBodyVertexCount> vertex_present_{};
  std::unique_ptr<Model> particle_model_;
  AnnealedParticleFilter filter_;
  double foot_height_mm_ = 0.0;  // the lowest foot vertex's height in the initial state
  // Undistorted pixel → floor point (x, z): the inverse of K [r1 r3 t]; empty when the camera
  // centre lies on the floor plane.
  std::optional<Eigen::Matrix3d> floor_from_pixel_;
  std::optional<FootReference> frame_foot_;        // this frame's, while track() runs
  std::optional<Eigen::Vector2d> last_ground_mm_;  // the previous frame's estimate (x, z)
  Eigen::Vector2d ground_step_mm_ = Eigen::Vector2d::Zero();  // recent step a frame (x, z)
  long frames_since_start_ = 0;                               // tracked since initialise()
};

/// Huber's ρ on Δ / scale (u² for |u| ≤ 1, 2|u| − 1 beyond), held at its value at `cap_mm`
/// beyond it: the foot term per unit weight.
double foot_penalty(double offset_mm, double scale_mm, double cap_mm);

}  // namespace duet
