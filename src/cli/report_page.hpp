// The HTML report of `duet report` and `duet demo` (issue #6, SPEC §10): what its charts show,
// computed here so it can be tested — the model pictures the thesis draws (frames in the first
// two PCA dimensions with each state's ellipse and the transitions above 0.01, Figs. 4.8/4.11;
// the eigen-energy curve, Fig. 5.6; the transition matrix as an image, Figs. 7.10–7.11) — and
// the page itself, one self-contained file drawn by web/src/report.js with Vega-Lite.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "duet/io/motion_clip.hpp"
#include "duet/model/dual_hmm.hpp"
#include "duet/model/eigenspace.hpp"
#include "duet/model/gaussian_hmm.hpp"
#include "duet/model/motion_model.hpp"

namespace duet::cli {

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

/// One chart of per-frame curves (e.g. standard vs windowed response error): `series` holds
/// (name, value per frame); NaN values are gaps. `x` is the frame axis: empty means 0, 1, 2 …
struct ErrorChart {
  std::string title;
  std::string x_label = "frame";
  std::string y_label = "error (mm)";
  std::vector<double> x;
  std::vector<std::pair<std::string, std::vector<double>>> series;
};

/// A picture in the gallery: the file is read when the page is written and embedded as a
/// data: URL (PNG or JPEG, told by its signature).
struct Still {
  std::string path;
  std::string caption;
};

/// What a report shows, in page order: the headline metrics, the error charts, the model
/// pictures, the stills and the viewer.
struct ReportContent {
  std::string title = "duet report";
  std::string subtitle;  ///< one line under the title (e.g. what was run), may be empty
  /// Headline metrics: each top-level key is a table. An object of scalars is a two-column
  /// table; an object of objects (or an array of objects) is a table with a row each; top-level
  /// scalars are gathered into one "summary" table.
  nlohmann::json metrics = nlohmann::json::object();
  std::vector<ErrorChart> error_charts;
  std::vector<ModelPictures> models;
  std::vector<Still> stills;
  /// A relative link to the viewer page (`duet view`), shown as a link and an inline frame;
  /// empty: no viewer section.
  std::string viewer_href;
};

/// DUET_DATA of the page: the content as JSON with the stills embedded. Throws IoError for a
/// still that cannot be read, ParseError for one that is neither PNG nor JPEG,
/// InvalidArgument for a series whose length differs from its chart's x, or a viewer_href that
/// is not a relative reference (it has a scheme or starts with '/').
nlohmann::json report_data(const ReportContent& content);

/// How many charts the page draws for `content`: one per error chart and three per model
/// (PCA scatter, energy curve, transition matrix). window.duetReport.charts says the same.
int report_chart_count(const ReportContent& content);

/// Writes the report page to `path` (atomically: on any error no file is left): the HTML
/// around report_data(content) and the report bundle. Errors as report_data, plus
/// InvalidArgument when duet was built without the web bundles.
void write_report(const std::string& path, const ReportContent& content);

}  // namespace duet::cli
