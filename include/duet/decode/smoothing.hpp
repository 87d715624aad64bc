// Trajectory post-processing: a weighted moving average over generated poses (thesis
// §6.3.5; default weights 1-2-3-2-1), centred for offline output or causal
// for a live character, batch and streaming through one filter.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace duet {

/// Weights of the moving average, oldest tap first; the middle tap is the current frame, so the
/// length is odd. All ≥ 0 with a positive sum. `causal` keeps only the middle tap and those
/// before it (renormalised), so the filter never waits for a future frame. A single weight
/// {1} is the identity.
struct SmoothingOptions {
  std::vector<double> weights{1.0, 2.0, 3.0, 2.0, 1.0};
  bool causal = false;

  /// Every problem ("weight 1 must be ≥ 0, got -2"): weights not empty, an odd number of them,
  /// each ≥ 0, and a positive sum of those used (causal: the middle one and those before it).
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "invalid smoothing options: …" listing every problem.
  void validate() const;
};

/// Frames of look-ahead the filter needs: (weights.size() − 1) / 2 centred, 0 causal.
int smoothing_lookahead(const SmoothingOptions& options);

/// A streaming weighted moving average over row vectors (any dimension, fixed per filter).
/// Output frame t is Σ_k w_k x_{t+k} / Σ_k w_k over the taps k whose frame exists: at the ends
/// of the sequence the missing taps are dropped and the rest renormalised, so a constant
/// sequence stays constant. Frames come out in order, each as soon as its last tap is known.
class MovingAverage {
 public:
  /// Throws InvalidArgument (SmoothingOptions::validate).
  explicit MovingAverage(SmoothingOptions options);

  /// Adds frame number frames_pushed(); returns the smoothed frame that became complete, if any.
  std::optional<Eigen::VectorXd> push(const Eigen::Ref<const Eigen::VectorXd>& frame);
  /// The smoothed frames still waiting for look-ahead, in order. The filter is then empty.
  std::vector<Eigen::VectorXd> finish();

  int lookahead() const { return lookahead_; }
  Eigen::Index frames_pushed() const { return pushed_; }

 private:
  Eigen::VectorXd output_at(Eigen::Index frame) const;

  std::vector<double> weights_;  // taps for offsets −half … +half (causal: +half.. are zero)
  int half_ = 0;
  int lookahead_ = 0;
  std::deque<Eigen::VectorXd> history_;  // frames [pushed_ − history_.size(), pushed_)
  Eigen::Index pushed_ = 0;
  Eigen::Index emitted_ = 0;
};

/// Smooths every row of `frames` (rows are frames) with the same filter as MovingAverage.
Eigen::MatrixXd smooth_frames(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                              const SmoothingOptions& options = {});

}  // namespace duet
