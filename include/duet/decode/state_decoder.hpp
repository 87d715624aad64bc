// Streaming state decoders over an HMM's log-emissions (thesis §6.3): the standard offline Viterbi
// (thesis §6.3.1), the thesis's windowed Viterbi (§6.3.2, with its latency corrected) and the exact
// online Viterbi (beyond, thesis §8.2). All three share the HMM kernels' viterbi_step.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace duet {

/// One decided frame. `frame` is 0-based in push order; `state` in [0, n); `latency_frames` is
/// how many frames after `frame` had been pushed when the decision was made (0: decided as soon
/// as its own frame arrived). Decisions made by finish() count up to the last pushed frame.
struct DecodedState {
  Eigen::Index frame = 0;
  int state = 0;
  Eigen::Index latency_frames = 0;
};

enum class DecoderKind { Standard, Windowed, Online };
/// "standard" | "windowed" | "online"; InvalidArgument otherwise.
DecoderKind parse_decoder_kind(const std::string& name);
std::string to_string(DecoderKind kind);

/// Where the windowed decoder's first step starts. Middle: π one-hot on state (n+1)/2, 1-based
/// (thesis eq. 6.3.9; 0-based (n − 1) / 2), which is then frame 0's state. ModelPrior: frame 0's
/// state is the first of the best path over frames 0 … T−1 under the model's π.
enum class WindowStart { Middle, ModelPrior };
/// "middle" | "prior"; InvalidArgument otherwise.
WindowStart parse_window_start(const std::string& name);
std::string to_string(WindowStart start);

/// Options of every decoder; each uses the fields of its kind. `window` is the thesis's T (≥ 2):
/// the state of frame k comes from the Viterbi path over frames k−1 … k+T−2 with π one-hot on
/// frame k−1's state, so its latency is T − 2 frames (the thesis says 1: docs/decode.md).
/// `latency_cap` (online, ≥ 0): a frame still undecided that many frames later gets the current
/// best path's state, and every path disagreeing with it is dropped so later decisions stay
/// consistent with it.
struct DecoderOptions {
  DecoderKind kind = DecoderKind::Online;
  int window = 10;
  WindowStart window_start = WindowStart::ModelPrior;
  std::optional<int> latency_cap;

  /// Every problem: window T ≥ 2, latency cap ≥ 0 when set.
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "invalid decoder options: …" listing every problem.
  void validate() const;
};

/// A streaming decoder. Inputs per frame: the n log-emission values log b_i(o_t). Invariants:
/// frames are emitted exactly once each, in increasing order, and after finish() every pushed
/// frame has been emitted. Layout of the model: log_initial (n), log_transition (n × n) with
/// entry (i, j) = log P(state j at t + 1 | state i at t); −∞ allowed.
class StateDecoder {
 public:
  virtual ~StateDecoder() = default;
  /// Appends the frames decided by this frame to `out`. Throws DimensionError for a row of the
  /// wrong length, NumericalError for a non-finite-or-−∞ value that leaves no possible path.
  virtual void push(const Eigen::Ref<const Eigen::VectorXd>& log_emission,
                    std::vector<DecodedState>& out) = 0;
  /// Appends every frame not yet decided. The decoder can then not be pushed again.
  virtual void finish(std::vector<DecodedState>& out) = 0;
  virtual Eigen::Index frames_pushed() const = 0;
};

/// Throws InvalidArgument (bad options) or DimensionError (inconsistent model sizes).
std::unique_ptr<StateDecoder> make_decoder(const DecoderOptions& options,
                                           const Eigen::Ref<const Eigen::VectorXd>& log_initial,
                                           const Eigen::Ref<const Eigen::MatrixXd>& log_transition);

/// Pushes every row of `log_emissions` (T × n) through a fresh decoder, then finishes. The
/// decisions come back sorted by frame.
std::vector<DecodedState> decode_all(const DecoderOptions& options,
                                     const Eigen::Ref<const Eigen::VectorXd>& log_initial,
                                     const Eigen::Ref<const Eigen::MatrixXd>& log_transition,
                                     const Eigen::Ref<const Eigen::MatrixXd>& log_emissions);

}  // namespace duet
