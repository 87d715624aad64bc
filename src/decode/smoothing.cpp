#include "duet/decode/smoothing.hpp"

#include <fmt/format.h>

#include <numeric>
#include <string>

#include "duet/io/error.hpp"

namespace duet {

std::vector<std::string> SmoothingOptions::problems() const {
  std::vector<std::string> p;
  const auto& w = weights;
  if (w.empty()) p.emplace_back("weights must not be empty");
  if (!w.empty() && w.size() % 2 == 0)
    p.push_back(fmt::format(
        "weights must be an odd number (the middle one is the current frame), got {}", w.size()));
  for (std::size_t i = 0; i < w.size(); ++i)
    if (!(w[i] >= 0.0)) p.push_back(fmt::format("weight {} must be ≥ 0, got {}", i, w[i]));
  if (!w.empty() && w.size() % 2 == 1) {
    const std::size_t half = w.size() / 2;
    const double used =
        causal ? std::accumulate(w.begin(), w.begin() + static_cast<long>(half) + 1, 0.0)
               : std::accumulate(w.begin(), w.end(), 0.0);
    if (!(used > 0.0))
      p.push_back(fmt::format("weights{} must have a positive sum, got {}",
                              causal ? " used (the middle one and those before it)" : "", used));
  }
  return p;
}

void SmoothingOptions::validate() const { throw_problems("invalid smoothing options", problems()); }

int smoothing_lookahead(const SmoothingOptions& options) {
  return options.causal ? 0 : static_cast<int>(options.weights.size() / 2);
}

MovingAverage::MovingAverage(SmoothingOptions options) {
  options.validate();
  weights_ = std::move(options.weights);
  half_ = static_cast<int>(weights_.size() / 2);
  if (options.causal)
    for (std::size_t k = static_cast<std::size_t>(half_) + 1; k < weights_.size(); ++k)
      weights_[k] = 0.0;
  lookahead_ = options.causal ? 0 : half_;
}

Eigen::VectorXd MovingAverage::output_at(Eigen::Index frame) const {
  const Eigen::Index first_held = pushed_ - static_cast<Eigen::Index>(history_.size());
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(history_.front().size());
  double weight_sum = 0.0;
  for (int k = -half_; k <= half_; ++k) {
    const Eigen::Index f = frame + k;
    const double w = weights_[static_cast<std::size_t>(k + half_)];
    if (f < first_held || f >= pushed_ || w == 0.0) continue;
    sum += w * history_[static_cast<std::size_t>(f - first_held)];
    weight_sum += w;
  }
  // The middle tap of a centred filter could be the only zero one; fall back to the frame itself.
  if (weight_sum == 0.0) return history_[static_cast<std::size_t>(frame - first_held)];
  return sum / weight_sum;
}

std::optional<Eigen::VectorXd> MovingAverage::push(const Eigen::Ref<const Eigen::VectorXd>& frame) {
  if (!history_.empty() && frame.size() != history_.front().size())
    throw DimensionError("smoothing: frame length", history_.front().size(), frame.size());
  history_.emplace_back(frame);
  ++pushed_;
  // Keep exactly the frames a future output can still need: half_ behind the next output.
  std::optional<Eigen::VectorXd> out;
  if (pushed_ - 1 - emitted_ >= lookahead_) out = output_at(emitted_++);
  while (static_cast<Eigen::Index>(history_.size()) > 0 &&
         pushed_ - static_cast<Eigen::Index>(history_.size()) < emitted_ - half_)
    history_.pop_front();
  return out;
}

std::vector<Eigen::VectorXd> MovingAverage::finish() {
  std::vector<Eigen::VectorXd> out;
  while (emitted_ < pushed_) out.push_back(output_at(emitted_++));
  history_.clear();
  return out;
}

Eigen::MatrixXd smooth_frames(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                              const SmoothingOptions& options) {
  MovingAverage filter(options);
  Eigen::MatrixXd out(frames.rows(), frames.cols());
  Eigen::Index next = 0;
  for (Eigen::Index t = 0; t < frames.rows(); ++t)
    if (auto row = filter.push(frames.row(t).transpose())) out.row(next++) = row->transpose();
  for (const auto& row : filter.finish()) out.row(next++) = row.transpose();
  return out;
}

}  // namespace duet
