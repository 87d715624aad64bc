// Held-out evaluation of the character's response (thesis §6.6; docs/decode.md): train a
// dual HMM on some pairs, generate B for other pairs with every decoder, and measure the
// per-frame error (mm) beside the two baselines — so `duet eval respond` stays one call.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "duet/decode/response.hpp"
#include "duet/model/dual_hmm.hpp"

namespace duet {

/// A test pair with a name for reports (e.g. "shaking/pair_2_rec_1").
struct NamedPair {
  std::string name;
  TrainingPair pair;
};

/// One decoder configuration to evaluate; `name` is its key in reports.
struct DecoderSetting {
  std::string name;
  ResponseOptions options;
};

/// The four decoder settings an evaluation measures, all sharing `base`'s trellis and smoothing:
/// "standard", "windowed" (base's window), "online" (uncapped) and "online_cap<cap>".
std::vector<DecoderSetting> evaluation_settings(const ResponseOptions& base,
                                                int capped_latency = 2);

/// Where a generated B's error lies (means over frames, mm unless said). `placement_mm`: the
/// distance of B's root point (known_body_axes' root, else the first point) from the true one;
/// `pose_mm`: the error with both roots put on the origin; `lag_frames`: the shift s in
/// [−max_lag, max_lag] at which generated frame t best matches true frame t − s (> 0: the
/// generated B is late), with `lagged_error_mm` its error there; `jump_mm` and `truth_jump_mm`:
/// the mean frame-to-frame move of a point in the generated and in the true B (a jittery
/// response has jump_mm well above truth_jump_mm).
struct ErrorSplit {
  double placement_mm = 0.0;
  double pose_mm = 0.0;
  int lag_frames = 0;
  double lagged_error_mm = 0.0;
  double jump_mm = 0.0;
  double truth_jump_mm = 0.0;
};
/// Throws InvalidArgument when the point names differ, DimensionError when the frames do.
ErrorSplit split_error(const MotionClip& generated, const MotionClip& truth, int max_lag = 30);

/// Where the two people touch (beyond the thesis: in a handshake or a pull the hands hold each
/// other, and a response that lets go shows in their distance, not in the mean error). The A
/// point and the B point that come closest over the model's recorded training frames: the least
/// 10th percentile of their distance (together at least a tenth of the time), so the choice
/// never looks at a test pair.
struct ContactPoints {
  std::string a_point, b_point;
  double training_distance_mm = 0.0;  ///< that 10th percentile
};
/// Throws InvalidArgument for a model without training frames.
ContactPoints contact_points(const DualHmm& model);
/// Per frame, the distance (mm) between A's and B's contact points (same frame count; the clips
/// must hold the points: InvalidArgument otherwise).
Eigen::VectorXd contact_distance_mm(const MotionClip& a, const MotionClip& b,
                                    const ContactPoints& contact);

/// A per-frame error curve (mm, mean over B's points), its mean over frames, and its split;
/// `contact_mm`: per frame, A's contact point's distance to this B's (ContactPoints; empty where
/// not measured).
struct ErrorCurve {
  double mean_error_mm = 0.0;
  Eigen::VectorXd per_frame_error_mm;
  ErrorSplit split;
  Eigen::VectorXd contact_mm;
};
/// per_frame_error_mm of `generated` against `truth` (same points in the same order, same frame
/// count) with its mean and split. Throws InvalidArgument when the point names differ.
ErrorCurve error_curve(const MotionClip& generated, const MotionClip& truth);

struct DecoderEvaluation {
  std::string name;
  ErrorCurve error;
  std::vector<int> states;                   ///< decoded state per frame
  std::vector<Eigen::Index> latency_frames;  ///< per frame, decoder + smoothing look-ahead
};

/// One test pair under every setting. `online_path_equals_offline`: the uncapped online
/// decoder's states equal the standard decoder's on every frame (false when either setting is
/// absent).
struct PairEvaluation {
  std::string name;
  Eigen::Index frames = 0;
  std::vector<DecoderEvaluation> decoders;
  ErrorCurve mean_pose_baseline;
  ErrorCurve nearest_neighbour_baseline;
  ErrorCurve nearest_neighbours_mean_baseline;  ///< baseline 3, k = knn_baseline_k(model)
  bool online_path_equals_offline = false;
  ContactPoints contact;             ///< contact_points(model)
  Eigen::VectorXd truth_contact_mm;  ///< the true B's contact distance per frame
};

/// The k of baseline 3: the one the model's training choice picked on its training pairs
/// (recorded in its selection), else 10.
int knn_baseline_k(const DualHmm& model);

/// Generates B for `test` with each setting and computes every error and contact distance. The
/// test pair's A must
/// have the model's A points and its B the model's B points (InvalidArgument otherwise).
PairEvaluation evaluate_pair(const DualHmm& model, const NamedPair& test,
                             const std::vector<DecoderSetting>& settings);

/// The baselines' names in reports, in order: "mean_pose", "nearest_neighbour", "knn_mean".
const std::vector<std::string>& baseline_names();
/// The curve of setting or baseline `name` in `pair`; InvalidArgument for an unknown name.
const ErrorCurve& curve_of(const PairEvaluation& pair, const std::string& name);

/// Frame-weighted mean error (mm) over several pairs of the setting `name` (baseline_names()
/// name the baselines). Throws InvalidArgument for an unknown name.
double pooled_mean_error_mm(const std::vector<PairEvaluation>& pairs, const std::string& name);
/// The frame-weighted mean of each field of the split over several pairs (lag: the
/// frame-weighted mean shift, rounded).
ErrorSplit pooled_error_split(const std::vector<PairEvaluation>& pairs, const std::string& name);

/// A training configuration that inner cross-validation may choose (beyond the thesis: which
/// combination of frame, trellis and model wins must be decided without looking at the held-out
/// pair; docs/decode.md). `name` is its key in reports, e.g. "room/diag/7".
struct ResponseCandidate {
  std::string name;
  DualHmmOptions training;
  ResponseOptions response;  ///< trellis and smoothing; the decoders are the settings' own
};

struct CandidateScore {
  std::string name;
  double inner_error_mm = 0.0;  ///< pooled over the inner folds and the settings
};

struct CandidateSelection {
  std::size_t chosen = 0;              ///< index into the candidates
  std::vector<CandidateScore> scores;  ///< one per candidate, in their order
};

/// Leave-one-group-out over the TRAINING pairs only: for each candidate, each group
/// (`groups[i]` is pair i's, e.g. the pair of people) is held out in turn, a model trained on
/// the others with the candidate's options, and the held-out pairs decoded with every setting
/// of evaluation_settings(candidate.response, capped_latency). A candidate's score is the mean
/// over those settings of their frame-weighted error; the least score wins (ties: the first).
/// Candidates run on `threads` threads (0: all cores); the result does not depend on it.
/// Throws InvalidArgument for fewer than 2 groups, no candidates or mismatched sizes, and
/// passes on a training error with the candidate's name.
CandidateSelection select_by_inner_cross_validation(
    const std::vector<NamedPair>& pairs, const std::vector<int>& groups,
    const std::vector<ResponseCandidate>& candidates, int capped_latency = 2, int threads = 0);

/// The report of an evaluation as `duet eval respond --json` prints it: "model" (states, dims,
/// frame, `training_pairs` (null when not given), the k of baseline 3), "response" (the options
/// evaluated), "test_pairs" (per pair: every decoder's and baseline's curve with its split and,
/// for decoders, median and max latency), "selection" (the model's recorded choice or null),
/// "mean_error_mm" and "error_split" pooled per setting, "online_path_equals_offline", and
/// "contact": the contact points with, per setting and for the truth ("truth"), the pooled mean
/// distance (mm) and the share of frames within 100 mm (curves and test pairs carry the per-frame
/// distances as "contact_mm").
nlohmann::json evaluation_json(const DualHmm& model, const std::vector<PairEvaluation>& results,
                               const ResponseOptions& response,
                               std::optional<std::size_t> training_pairs);

/// The automatic choice of a response model from its training pairs alone (beyond the thesis:
/// what `duet train dual` does without configuration flags). Candidates: every training
/// configuration (frame × states; diagonal Σ, `dims` PCA dimensions) crossed with every response
/// (neighbour means with k × lag × {all frames, the decoded state's cluster}, the thesis's
/// trellis with either rule, and the blend of trellis and neighbour mean for each k). Inner
/// validation: leave one group out (groups: pairs of people, or one a pair); with a single group
/// every pair is cut into `blocks` contiguous parts and each part is held out in turn. A
/// candidate's score is the MEDIAN over the held-out recordings (parts) of its error averaged over
/// the decoder settings: with three or four groups, one unusual pair of people decides a mean
/// (measured: a mean picked the wrong frame in 8 of 18 hhi folds), and a median does not. Least
/// score wins; ties: the first in grid order. The chosen response is recorded in the model
/// (DualHmmParts::response), the selection with every score in DualHmmParts::selection, with the k
/// of baseline 3 chosen the same way among the frame-by-frame neighbour means in the chosen frame.
struct ResponseChoiceOptions {
  DualHmmOptions base;  ///< seed, iterations, tolerance, floor; frame/states/dims are the grid's
  std::vector<CoordinateFrame> frames{CoordinateFrame::Room, CoordinateFrame::Body};
  int heading_frames = 100000;  ///< relative frame: A's mean heading over the whole input so far
  std::vector<int> states{8, 16};
  CovarianceType covariance = CovarianceType::Diagonal;
  int dims = 7;                  ///< capped at what the data hold
  std::optional<double> energy;  ///< set: the fewest dimensions holding it, instead of `dims`
  std::vector<int> neighbour_counts{1, 5, 20, 80};
  std::vector<double> lag_seconds{0.0, 1.0};
  std::optional<SynthesisKind> synthesis;  ///< set: only candidates of this kind
  bool try_within_state = true;
  bool try_trellis = true;  ///< the trellis and the blends (the only ones for Trellis, Blend)
  int blocks = 3;
  int capped_latency = 2;
  int threads = 0;  ///< 0: all cores; the choice does not depend on it

  /// Every problem: those of `base` (DualHmmOptions::problems, named as there), then every
  /// list to try not empty ("neighbour counts must not be empty"), heading_frames, states,
  /// dims and neighbour counts ≥ 1, lags finite and ≥ 0, energy in (0, 1] when set, a synthesis
  /// other than neighbours only with the trellis tried, blocks ≥ 2, capped_latency and
  /// threads ≥ 0.
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "response choice: …" listing every problem.
  void validate() const;
};

/// What a command line or a script fixes of the choice (unset: chosen) and the training
/// settings; to_choice_options makes the options (and validates them).
struct ResponseChoiceRequest {
  std::optional<int> states;
  std::optional<CoordinateFrame> frame;
  std::optional<int> heading_frames;
  std::optional<CovarianceType> covariance;
  std::optional<int> dims;
  std::optional<double> energy;
  std::optional<SynthesisKind> synthesis;
  std::optional<int> neighbours;
  std::optional<double> lag_seconds;
  TurnedCopies turned_copies = TurnedCopies::Missing;
  bool separate_eigenspaces = false;
  double transition_floor = 0.0;
  int iterations = 50;
  double tolerance = 1e-5;
  std::uint64_t seed = 1;
  int threads = 0;
};
ResponseChoiceOptions to_choice_options(const ResponseChoiceRequest& request);

struct ResponseChoice {
  DualHmm model;  ///< trained on every pair with the chosen configuration; choice recorded
  ResponseOptions response;
  std::string chosen;
  std::vector<CandidateScore> scores;  ///< inner_error_mm: the median described above
  int folds = 0;
  int knn_baseline_k = 10;
  DualHmmReport report;  ///< of the final training on every pair
};
/// Throws InvalidArgument (options, no pairs, mismatched groups) and passes on training errors
/// naming the candidate and fold. `progress(done, total)`, if given, after each training.
ResponseChoice choose_response_model(
    const std::vector<NamedPair>& pairs, const std::vector<int>& groups,
    const ResponseChoiceOptions& options,
    const std::function<void(std::size_t, std::size_t)>& progress = {});

/// Pairs [0, split) frames of `pair` and [split, end) as a train/test split of one recording
/// (the CMU squats have a single pair). Throws InvalidArgument unless 0 < split < frames.
std::pair<TrainingPair, TrainingPair> split_pair(const TrainingPair& pair, Eigen::Index split);

}  // namespace duet
