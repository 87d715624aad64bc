// Held-out evaluation of the character's response (SPEC §6 "Accuracy", thesis §6.6): train a
// dual HMM on some pairs, generate B for other pairs with every decoder, and measure the
// per-frame error (mm) beside the two baselines — so `duet eval respond` stays one call.
#pragma once

#include <Eigen/Core>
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

/// The four settings issue #4 measures, all sharing `base`'s trellis and smoothing:
/// "standard", "windowed" (base's window), "online" (uncapped) and "online_cap<cap>".
std::vector<DecoderSetting> evaluation_settings(const ResponseOptions& base,
                                                int capped_latency = 2);

/// A per-frame error curve (mm, mean over B's points) and its mean over frames.
struct ErrorCurve {
  double mean_error_mm = 0.0;
  Eigen::VectorXd per_frame_error_mm;
};
/// per_frame_error_mm of `generated` against `truth` (same points in the same order, same frame
/// count) with its mean. Throws InvalidArgument when the point names differ.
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
  bool online_path_equals_offline = false;
};

/// Generates B for `test` with each setting and computes every error. The test pair's A must
/// have the model's A points and its B the model's B points (InvalidArgument otherwise).
PairEvaluation evaluate_pair(const DualHmm& model, const NamedPair& test,
                             const std::vector<DecoderSetting>& settings);

/// Frame-weighted mean error (mm) over several pairs of the setting `name` ("mean_pose" and
/// "nearest_neighbour" name the baselines). Throws InvalidArgument for an unknown name.
double pooled_mean_error_mm(const std::vector<PairEvaluation>& pairs, const std::string& name);

/// A training configuration that inner cross-validation may choose (beyond SPEC: issue #4
/// asks which combination of frame, trellis and model wins, and that must be decided without
/// looking at the held-out pair). `name` is its key in reports, e.g. "room/diag/7".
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

/// Pairs [0, split) frames of `pair` and [split, end) as a train/test split of one recording
/// (the CMU squats have a single pair). Throws InvalidArgument unless 0 < split < frames.
std::pair<TrainingPair, TrainingPair> split_pair(const TrainingPair& pair, Eigen::Index split);

}  // namespace duet
