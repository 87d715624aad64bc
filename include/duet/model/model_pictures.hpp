// The pictures the thesis draws of a motion model, computed from the model so they can be tested
// and drawn by any front end: the frames in the plane of the first two eigen-dimensions with
// each state's covariance ellipse and the transitions above 0.01 (thesis Figs. 4.8/4.11), the
// eigen-energy curve (Fig. 5.6) and the transition matrix as an image (Figs. 7.10–7.11). `duet
// report` and `duet demo` put them on their page (web/src/report.js draws them).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "duet/io/motion_clip.hpp"
#include "duet/model/dual_hmm.hpp"
#include "duet/model/eigenspace.hpp"
#include "duet/model/gaussian_hmm.hpp"
#include "duet/model/motion_model.hpp"

namespace duet {

struct ModelPictureOptions {
  /// The ellipse drawn for a state is its `sigma`-σ contour: the points at Mahalanobis
  /// distance `sigma` from the mean. The report uses 1σ (semi-axes √λ of the 2×2 covariance).
  double sigma = 1.0;
  /// Transitions i → j (i ≠ j) with A(i, j) strictly above this are drawn (thesis Fig. 4.11).
  double transition_threshold = 0.01;
  /// Points on each ellipse outline (the first and last are not repeated).
  int outline_points = 64;
  /// At most this many frames are drawn as points; above it every ⌈N / max⌉-th frame is kept
  /// (a scatter of more points is slow in a browser and no easier to read).
  long max_points = 20000;

  /// Every problem ("sigma must be finite and > 0, got 0"): sigma finite and > 0, transition
  /// threshold in [0, 1), outline points ≥ 3, max points ≥ 1.
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "model pictures: …" listing every problem.
  void validate() const;
};

/// One state's ellipse in the plane of the first two eigen-dimensions.
struct StateEllipse {
  Eigen::Index state = 0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  /// `outline_points` points (x, y) going once round the contour, counter-clockwise, starting
  /// at the end of the major semi-axis (the eigenvector of the larger eigenvalue).
  std::vector<Eigen::Vector2d> outline;
};

/// A transition i → j drawn as a line between the two state means.
struct StateTransition {
  Eigen::Index from = 0;
  Eigen::Index to = 0;
  double probability = 0.0;
};

/// Everything the report draws of one motion model. Coordinates are the model's reduced
/// (eigenspace) coordinates, in mm, dimensions 1 and 2 (a 1-D model gets 0 as its second).
struct ModelPictures {
  std::string label;  ///< e.g. "tracking HMM" or "dual model (person A)"
  double sigma = 1.0;
  double transition_threshold = 0.01;
  Eigen::Index states = 0;
  Eigen::Index dims = 0;  ///< kept eigen-dimensions k (the HMM's dimension)
  /// energy_curve[j] = share of the energy in the first j + 1 dimensions (ends at 1).
  std::vector<double> energy_curve;
  double kept_energy = 0.0;  ///< energy_curve[dims − 1]
  /// The drawn frames: coordinates, Viterbi state, which sequence and which frame of it.
  std::vector<Eigen::Vector2d> points;
  std::vector<Eigen::Index> point_state;
  std::vector<Eigen::Index> point_sequence;
  std::vector<Eigen::Index> point_frame;
  long frames_total = 0;               ///< frames given (points may be a subsample, see max_points)
  std::vector<StateEllipse> ellipses;  ///< one a state, in state order
  std::vector<StateTransition> transitions;  ///< row-major order (from, then to)
  Eigen::MatrixXd transition;                ///< A, n × n, A(i, j) = P(j at t+1 | i at t)

  /// The pictures as the report page reads them (one entry of DUET_DATA.models): the fields
  /// above under the same names, points and outlines as {"x": […], "y": […]} arrays, transitions
  /// as {"from", "to", "p"}, A as "transition_matrix" (rows); non-finite energies are null.
  nlohmann::json to_json() const;
};

/// The `sigma`-σ contour of a 2-D Gaussian N(mean, covariance): mean + sigma · Σ^{1/2} (cos θ,
/// sin θ) in Σ's eigenbasis, θ = 2π i / points, i = 0 … points − 1. Semi-axes sigma · √λ₁,₂
/// along the eigenvectors. Throws InvalidArgument for points < 3 or sigma ≤ 0, NumericalError
/// for a covariance that is not symmetric positive semi-definite.
std::vector<Eigen::Vector2d> covariance_ellipse(const Eigen::Vector2d& mean,
                                                const Eigen::Matrix2d& covariance, double sigma,
                                                int points);

/// The transitions i → j, i ≠ j, with A(i, j) > threshold, in row-major order.
std::vector<StateTransition> transitions_above(const Eigen::Ref<const Eigen::MatrixXd>& transition,
                                               double threshold);

/// The pictures of an HMM living in `space`: `reduced_sequences[s]` is sequence s projected
/// (T_s × hmm.dims()); each is decoded with hmm.viterbi. A state's ellipse is its covariance's
/// top-left 2 × 2 block (the HMM lives in the eigenspace, so that is its marginal in the first
/// two eigen-dimensions). Throws DimensionError for a sequence of the wrong width,
/// InvalidArgument for bad options.
ModelPictures model_pictures(const Eigenspace& space, const GaussianHmm& hmm,
                             std::span<const Eigen::MatrixXd> reduced_sequences,
                             const ModelPictureOptions& options = {});

/// The same for a motion model and clips holding the model's points in its order (columns_for_
/// points): each is moved to model.frame and projected. DimensionError for a clip with another
/// number of coordinates.
ModelPictures model_pictures(const MotionModel& model, std::span<const MotionClip> clips,
                             const ModelPictureOptions& options = {});

/// Person A's side of the dual model: its eigenspace, the shared π and A with A's emissions, and
/// A's training frames (as one sequence, the pairs concatenated in training order).
ModelPictures model_pictures(const DualHmm& model, const ModelPictureOptions& options = {});

}  // namespace duet
