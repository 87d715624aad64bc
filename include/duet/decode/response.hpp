// The character's response (SPEC §6): person A's poses in, person B's out, through the dual-input
// HMM — decode the states (standard / windowed / online), choose training frames in the trellis,
// smooth, go back to full pose space and to the room. Streaming and batch share one pipeline.
// Also the per-frame error of §6.6 and its two baselines.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <memory>
#include <vector>

#include "duet/decode/smoothing.hpp"
#include "duet/decode/state_decoder.hpp"
#include "duet/decode/trellis.hpp"
#include "duet/io/motion_clip.hpp"
#include "duet/model/dual_hmm.hpp"

namespace duet {

/// Options of the whole response. `reconstruct_reduced`: output x = μ + U y of the chosen
/// training frame's reduced B vector (thesis §6.3.5); false: the stored full-space training
/// frame itself (keeps what PCA dropped).
struct ResponseOptions {
  DecoderOptions decoder;
  TrellisOptions trellis;
  SmoothingOptions smoothing;
  bool reconstruct_reduced = true;
};
void validate(const ResponseOptions& options);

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

}  // namespace duet
