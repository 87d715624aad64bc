#include "duet/segment/split_points.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "duet/io/error.hpp"
#include "duet/segment/morphology.hpp"

namespace duet {

Eigen::MatrixXd point_columns(const MotionClip& clip, const std::vector<std::string>& names) {
  Eigen::MatrixXd out(clip.frames(), 3 * static_cast<Eigen::Index>(names.size()));
  for (std::size_t p = 0; p < names.size(); ++p) {
    const Eigen::Index index = clip.index_of(names[p]);
    if (index < 0) {
      throw InvalidArgument(
          fmt::format("the clip has no point '{}' (needed by the model)", names[p]));
    }
    out.middleCols(3 * static_cast<Eigen::Index>(p), 3) =
        clip.positions_mm.middleCols(3 * index, 3);
  }
  return out;
}

ResponseOptions split_response_options() {
  ResponseOptions o = thesis_response_options();
  o.decoder.window_start = WindowStart::Middle;
  return o;
}

ErrorCurves error_difference_curves(const DualHmm& model, const MotionClip& a, const MotionClip& b,
                                    int window, const ResponseOptions& options) {
  if (a.frames() != b.frames()) {
    throw DimensionError("frames of B (a pair must be time-aligned with A)", a.frames(),
                         b.frames());
  }
  const Eigen::MatrixXd truth = point_columns(b, model.parts().point_names_b);
  auto errors = [&](DecoderKind kind) {
    ResponseOptions o = options;
    o.decoder.kind = kind;
    o.decoder.window = window;
    const ResponseResult result = respond(model, a, o);
    return per_frame_error_mm(result.b.positions_mm, truth);
  };
  ErrorCurves curves;
  curves.standard = errors(DecoderKind::Standard);
  curves.windowed = errors(DecoderKind::Windowed);
  curves.difference = curves.standard - curves.windowed;
  return curves;
}

std::vector<std::string> SplitOptions::problems() const {
  std::vector<std::string> p;
  if (element < 1)
    p.push_back(fmt::format("structuring element length must be ≥ 1 frame, got {}", element));
  if (min_distance < 1)
    p.push_back(
        fmt::format("minimum distance between splits must be ≥ 1 frame, got {}", min_distance));
  if (threshold && !(std::isfinite(*threshold) && *threshold >= 0.0))
    p.push_back(fmt::format("peak threshold must be finite and ≥ 0, got {}", *threshold));
  return p;
}

void SplitOptions::validate() const { throw_problems("split options", problems()); }

SplitResult find_split_points(const Eigen::Ref<const Eigen::VectorXd>& curve,
                              const SplitOptions& options) {
  options.validate();
  SplitResult result;
  result.top_hat = top_hat(curve, options.element);
  const Eigen::VectorXd& h = result.top_hat;
  const Eigen::Index n = h.size();
  if (options.threshold) {
    result.threshold = *options.threshold;
  } else {
    const double mean = h.mean();
    const double sd = std::sqrt((h.array() - mean).square().sum() / static_cast<double>(n));
    result.threshold = mean + 2.0 * sd;
  }

  // One candidate per maximal run above H: its arg max, earliest on ties.
  std::vector<Eigen::Index> candidates;
  for (Eigen::Index t = 0; t < n;) {
    if (!(h(t) > result.threshold)) {
      ++t;
      continue;
    }
    Eigen::Index best = t;
    for (; t < n && h(t) > result.threshold; ++t) {
      if (h(t) > h(best)) best = t;
    }
    candidates.push_back(best);
  }
  if (candidates.empty()) {
    throw NumericalError(fmt::format(
        "no peak of the top-hat (element {} frames) exceeds the threshold {:.4g}: the top-hat's "
        "maximum is {:.4g}, the curve's maximum {:.4g}",
        options.element, result.threshold, h.maxCoeff(), curve.maxCoeff()));
  }

  // Enforce the minimum distance greedily from the highest peak down.
  std::vector<Eigen::Index> order(candidates.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index x, Eigen::Index y) {
    return h(candidates[static_cast<std::size_t>(x)]) > h(candidates[static_cast<std::size_t>(y)]);
  });
  std::vector<Eigen::Index> kept;
  for (const Eigen::Index i : order) {
    const Eigen::Index c = candidates[static_cast<std::size_t>(i)];
    const bool near = std::any_of(kept.begin(), kept.end(), [&](Eigen::Index k) {
      return std::abs(k - c) < options.min_distance;
    });
    if (!near) kept.push_back(c);
  }
  std::sort(kept.begin(), kept.end());
  for (const Eigen::Index s : kept) {
    if (s == 0) continue;  // would leave an empty first part
    result.splits.push_back(s);
    result.peak_heights.push_back(h(s));
  }
  result.parts = parts_between(result.splits, n);
  return result;
}

PairSplit split_pair(const DualHmm& model, const TrainingPair& pair, int window,
                     const SplitOptions& split, const ResponseOptions& response) {
  PairSplit out;
  out.curves = error_difference_curves(model, pair.a, pair.b, window, response);
  out.split = find_split_points(out.curves.difference, split);
  return out;
}

std::vector<Eigen::Index> rescale_frames(const std::vector<Eigen::Index>& frames, double from_fps,
                                         double to_fps) {
  if (!(from_fps > 0.0 && to_fps > 0.0)) {
    throw InvalidArgument(fmt::format("frame rates must be > 0, got {} and {}", from_fps, to_fps));
  }
  std::vector<Eigen::Index> out;
  for (const Eigen::Index f : frames) {
    const auto g =
        static_cast<Eigen::Index>(std::llround(static_cast<double>(f) * to_fps / from_fps));
    if (out.empty() || out.back() != g) out.push_back(g);
  }
  return out;
}

}  // namespace duet
