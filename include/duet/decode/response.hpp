// The character's response (thesis §6.3; docs/decode.md): person A's poses in, person B's out,
// through the dual-input HMM — decode the states (standard / windowed / online), choose training
// frames in the trellis, smooth, go back to full pose space and to the room. Streaming and batch
// share one pipeline. Also the per-frame error of §6.6 and its two baselines.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "duet/decode/smoothing.hpp"
#include "duet/decode/state_decoder.hpp"
#include "duet/decode/trellis.hpp"
#include "duet/io/motion_clip.hpp"
#include "duet/model/dual_hmm.hpp"

namespace duet {

/// How B's pose is made from the decoded states.
/// Trellis: the thesis's path — one training frame of the decoded state's cluster per input
/// frame, chosen in the trellis (docs/decode.md).
/// Neighbours (beyond the thesis): the mean of B over the `k` training frames nearest to A's
/// current full pose in the model's frame, searched among the decoded state's cluster when
/// `within_state`, else among all training frames. With `lag_frames` > 0 the distance also
/// compares A's pose `lag_frames` earlier (weighted by `lag_weight`), so a partner who follows
/// A late can be answered. Measured on new people, a mean over many neighbours beats a single
/// training frame: the single nearest frame carries that training pair's own quirks.
/// Blend: the mean of the two (the trellis's frame and the neighbour mean), whose errors differ.
enum class SynthesisKind { Trellis, Neighbours, Blend };
/// "trellis" | "neighbours" | "blend"; InvalidArgument otherwise.
SynthesisKind parse_synthesis_kind(const std::string& name);
std::string to_string(SynthesisKind kind);

struct NeighbourOptions {
  int k = 20;                 ///< ≥ 1; more than the candidates available: all of them
  bool within_state = false;  ///< search the decoded state's cluster only
  int lag_frames = 0;         ///< ≥ 0
  double lag_weight = 1.0;    ///< > 0, finite

  /// Every problem ("k must be ≥ 1, got 0"): k ≥ 1, lag_frames ≥ 0, lag_weight finite and > 0.
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "neighbours: …" listing every problem.
  void validate() const;
};

/// Options of the whole response. `reconstruct_reduced` (trellis): output x = μ + U y of the
/// chosen training frame's reduced B vector (thesis §6.3.5); false: the stored full-space
/// training frame itself (keeps what PCA dropped). The neighbour mean always averages the
/// full-space training frames.
struct ResponseOptions {
  DecoderOptions decoder;
  SynthesisKind synthesis = SynthesisKind::Neighbours;
  NeighbourOptions neighbours;
  TrellisOptions trellis;
  SmoothingOptions smoothing;
  bool reconstruct_reduced = true;

  /// Every problem of the parts, each prefixed with its part: "decoder: ", "neighbours: ",
  /// "trellis: ", "smoothing: " (DecoderOptions::problems and the others).
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "invalid response options: …" listing every problem.
  void validate() const;
};

/// The options as JSON (every field) and back; from_json takes a missing key as its default
/// and throws ParseError naming `source` and the key for a wrong value.
nlohmann::json to_json(const ResponseOptions& options);
ResponseOptions response_options_from_json(const nlohmann::json& j, const std::string& source);

/// What a caller changes of a model's recorded response (unset: kept). `latency_cap` < 0
/// removes the cap; `smoothing_weights` {1} is no smoothing; `causal_smoothing` true makes the
/// smoothing causal (false keeps the base's).
struct ResponseOverrides {
  std::optional<DecoderKind> decoder;
  std::optional<int> window;
  std::optional<WindowStart> window_start;
  std::optional<int> latency_cap;
  std::optional<SynthesisKind> synthesis;
  std::optional<int> neighbours;
  std::optional<int> lag_frames;
  std::optional<bool> within_state;
  std::optional<TrellisRule> trellis;
  std::optional<double> trellis_weight;
  std::optional<std::vector<double>> smoothing_weights;
  bool causal_smoothing = false;
};
/// A response's overrides as a user spells them — the command line's flags and the Python
/// module's keywords both fill this, and parse_response_overrides turns it into overrides: kinds
/// by name (parse_decoder_kind, parse_window_start, parse_synthesis_kind, parse_trellis_rule),
/// smoothing weights as text (parse_smoothing_weights). Unset: kept.
struct ResponseOverrideText {
  std::optional<std::string> decoder;
  std::optional<int> window;
  std::optional<std::string> window_start;
  std::optional<int> latency_cap;
  std::optional<std::string> synthesis;
  std::optional<int> neighbours;
  std::optional<int> lag_frames;
  std::optional<bool> within_state;
  std::optional<std::string> trellis;
  std::optional<double> trellis_weight;
  std::optional<std::string> smoothing;
  bool causal_smoothing = false;
};
/// "1,2,3,2,1" → those weights; "0" or "none" → {1} (no smoothing). InvalidArgument for a field
/// that is not a number.
std::vector<double> parse_smoothing_weights(const std::string& text);
/// The overrides `text` spells; every name that is wrong is appended to `problems` (the values
/// themselves are checked by with_overrides).
ResponseOverrides parse_response_overrides(const ResponseOverrideText& text,
                                           std::vector<std::string>& problems);

/// `base` with every override given applied, then validated (InvalidArgument listing every
/// problem). The command line and the Python module both answer through it.
ResponseOptions with_overrides(ResponseOptions base, const ResponseOverrides& overrides);

/// The thesis's response (trellis synthesis, shortest-path rule, 1-2-3-2-1 smoothing): what a
/// dual model file without recorded settings is answered with.
ResponseOptions thesis_response_options();
/// The settings recorded in the model by its training choice (DualHmmParts::response), else
/// thesis_response_options(). The decoder kind stays the caller's to choose: the recorded one
/// is returned, and a command overrides it from its flags.
ResponseOptions recorded_response_options(const DualHmm& model);

/// One generated frame of B: `pose_mm` (3 P_B) in the input's room frame; `state` the decoded
/// state; `training_frame` the trellis's choice (row of the model's training frames);
/// `latency_frames` how many input frames after `frame` had arrived when it came out (decoder +
/// smoothing look-ahead).
struct GeneratedFrame {
  Eigen::Index frame = 0;
  Eigen::VectorXd pose_mm;
  int state = 0;
  Eigen::Index training_frame = 0;
  Eigen::Index latency_frames = 0;
};

/// Streams A's poses through the model. The standard decoder decides everything in finish()
/// and then solves the trellis offline (the exact shortest path); the windowed and online
/// decoders use the causal trellis. Frames come out once each, in order. The model must
/// outlive the stream.
class ResponseStream {
 public:
  /// Throws InvalidArgument (options).
  ResponseStream(const DualHmm& model, const ResponseOptions& options);
  ~ResponseStream();

  /// One A pose (3 P_A, mm, room frame, the model's A points in order). Throws DimensionError
  /// for a wrong length, NumericalError for a non-finite value (naming the frame).
  std::vector<GeneratedFrame> push(const Eigen::Ref<const Eigen::VectorXd>& a_pose_mm);
  std::vector<GeneratedFrame> finish();
  Eigen::Index frames_pushed() const { return pushed_; }

 private:
  void take_decisions(std::vector<GeneratedFrame>& out, bool finishing);
  void synthesise(Eigen::Index frame, int state, Eigen::Index item,
                  std::vector<GeneratedFrame>& out);

  const DualHmm* model_;
  ResponseOptions options_;
  std::unique_ptr<StateDecoder> decoder_;
  CausalTrellis trellis_;
  MovingAverage smoother_;
  std::vector<DecodedState> decided_;
  // Per input frame not yet output, from `base_`: reduced A, model_from_room, state, item.
  Eigen::Index base_ = 0;
  std::deque<Eigen::VectorXd> a_reduced_;
  std::deque<SceneTransform> model_from_room_;
  std::deque<int> states_;
  std::deque<Eigen::Index> items_;
  Eigen::Index pushed_ = 0;
  Eigen::Index smoothed_ = 0;
  // Neighbour synthesis: per input frame not yet output, its feature vector (A's full pose in
  // the model frame, then the lagged pose); A's recent model-frame poses for the lag; the
  // training frames' features.
  std::deque<Eigen::VectorXd> features_;
  std::deque<Eigen::VectorXd> recent_a_model_;
  Eigen::MatrixXd training_features_;
  // A's latest frames (the last one, or heading_frames of them in the relative frame).
  MotionClip one_frame_;
  Eigen::MatrixXd emission_row_;
};

/// B for a whole clip of A. `b` has the model's B point names and A's fps; the other vectors
/// have one entry per frame.
struct ResponseResult {
  MotionClip b;
  std::vector<int> states;
  std::vector<Eigen::Index> training_frames;
  std::vector<Eigen::Index> latency_frames;
};
/// Checks `a` (the model's points, no NaN, at least one frame), then streams it.
ResponseResult respond(const DualHmm& model, const MotionClip& a, const ResponseOptions& options);
/// The same with the model's recorded settings (recorded_response_options).
ResponseResult respond(const DualHmm& model, const MotionClip& a);

/// Per frame, the mean over points of the Euclidean distance (mm) between `generated` and
/// `truth` (both T × 3P). DimensionError when the shapes differ.
Eigen::VectorXd per_frame_error_mm(const Eigen::Ref<const Eigen::MatrixXd>& generated,
                                   const Eigen::Ref<const Eigen::MatrixXd>& truth);

/// Baseline 1: B's mean training pose at every frame (in the model's frame, mapped back to the
/// room through A's body frame when the model is Relative).
MotionClip mean_pose_baseline(const DualHmm& model, const MotionClip& a);
/// Baseline 2: for each input frame the training A frame nearest in A's full pose space
/// (Euclidean, model frame; the same whatever dimensions the model keeps),
/// copied to its full-space B frame (mapped back likewise).
MotionClip nearest_neighbour_baseline(const DualHmm& model, const MotionClip& a);
/// Baseline 3: for each input frame the mean of the full-space B frames of the `k` training A
/// frames nearest in A's full pose (model frame), frame by frame (no state, no smoothing).
/// k = 1 is baseline 2. Throws InvalidArgument for k < 1.
MotionClip nearest_neighbours_mean_baseline(const DualHmm& model, const MotionClip& a, int k);

/// The `k` rows of `candidates` (all rows when `subset` is empty, else the rows it lists)
/// nearest to `query` in squared Euclidean distance, nearest first, ties by row order.
std::vector<Eigen::Index> nearest_rows(const Eigen::Ref<const Eigen::MatrixXd>& candidates,
                                       const Eigen::Ref<const Eigen::VectorXd>& query, int k,
                                       const std::vector<Eigen::Index>& subset = {});

}  // namespace duet
