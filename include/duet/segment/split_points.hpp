// Where to split a complex motion (thesis §7.2; docs/segment.md): the difference
// between the standard and the windowed decoders' per-frame errors on a long trial, its top-hat,
// the peaks above a threshold as split points, and the parts of the sequence between them.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "duet/decode/response.hpp"
#include "duet/io/motion_clip.hpp"
#include "duet/model/combined_hmm.hpp"
#include "duet/model/dual_hmm.hpp"

namespace duet {

/// Per-frame errors (mm, mean over B's points of the Euclidean distance to the real B, thesis §6.6)
/// of the response with the standard and with the windowed decoder, and
/// `difference(t)` = standard(t) − windowed(t), thesis e(t). All have one entry per frame.
struct ErrorCurves {
  Eigen::VectorXd standard;
  Eigen::VectorXd windowed;
  Eigen::VectorXd difference;
};

/// The response the split compares by default: the thesis's trellis synthesis and its windowed
/// decoder started on the middle state (thesis eq. 6.3.9), as the split was defined there.
ResponseOptions split_response_options();

/// Generates B from `a` twice through `model` — `options` with its decoder set to Standard, then
/// to Windowed with `window` (thesis T) — and measures both against `b`. `a` and `b` must be at
/// the model's rate with the same frame count; `b` must hold the model's B points (any order,
/// extra points ignored). Throws DimensionError (frame counts), InvalidArgument (a B point
/// missing, bad options).
ErrorCurves error_difference_curves(const DualHmm& model, const MotionClip& a, const MotionClip& b,
                                    int window,
                                    const ResponseOptions& options = split_response_options());

/// How peaks become split points. `element` is the top-hat's flat structuring element length L
/// (frames); a split is the arg max (earliest on ties) of each maximal run of frames whose
/// top-hat value exceeds `threshold` H (mm; unset: mean + 2 standard deviations of the top-hat
/// — stated in SplitResult::threshold). Splits closer than `min_distance` frames: the higher
/// peak is kept. A split at frame 0 would leave an empty first part and is not reported.
struct SplitOptions {
  int element = 15;
  std::optional<double> threshold;
  int min_distance = 1;

  /// Every problem ("structuring element length must be ≥ 1 frame, got 0"): element ≥ 1,
  /// min_distance ≥ 1, threshold finite and ≥ 0 when set.
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "split options: …" listing every problem.
  void validate() const;
};

/// Layout: `top_hat` has one entry per frame of the curve; `splits` are increasing frame indices
/// in (0, n), each the first frame of a new part; `peak_heights(i)` is top_hat at splits[i];
/// `parts` are the non-empty ranges [0, s_1), [s_1, s_2), …, [s_k, n).
struct SplitResult {
  Eigen::VectorXd top_hat;
  double threshold = 0.0;
  std::vector<Eigen::Index> splits;
  std::vector<double> peak_heights;
  std::vector<FrameRange> parts;
};

/// Top-hat of `curve`, peaks above the threshold, splits and parts. Throws InvalidArgument (bad
/// options, element longer than the curve), NumericalError when no frame of the top-hat exceeds
/// the threshold (the message gives the top-hat's and the curve's maxima) or the curve is not
/// finite.
SplitResult find_split_points(const Eigen::Ref<const Eigen::VectorXd>& curve,
                              const SplitOptions& options);

/// The error curves of a pair and the splits of their difference (the whole of thesis
/// §7.2's splitting, at the model's rate: `pair` must already be at model.parts().fps).
struct PairSplit {
  ErrorCurves curves;
  SplitResult split;
};
PairSplit split_pair(const DualHmm& model, const TrainingPair& pair, int window,
                     const SplitOptions& split,
                     const ResponseOptions& response = split_response_options());

/// Frame indices at `from_fps` moved to the nearest frame at `to_fps` (round(f · to / from)),
/// for using splits found at a model's rate on clips at another. Duplicates collapse.
std::vector<Eigen::Index> rescale_frames(const std::vector<Eigen::Index>& frames, double from_fps,
                                         double to_fps);

/// The columns of `clip` for the named points, in that order (3 a point). InvalidArgument
/// naming the first point the clip lacks.
Eigen::MatrixXd point_columns(const MotionClip& clip, const std::vector<std::string>& names);

}  // namespace duet
