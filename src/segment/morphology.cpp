#include "duet/segment/morphology.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "duet/io/error.hpp"

namespace duet {
namespace {

void check(const Eigen::Ref<const Eigen::VectorXd>& f, int length) {
  if (length < 1) {
    throw InvalidArgument(fmt::format("structuring element length must be ≥ 1, got {}", length));
  }
  if (length > f.size()) {
    throw InvalidArgument(
        fmt::format("structuring element of length {} is longer than the curve ({} samples)",
                    length, f.size()));
  }
  for (Eigen::Index t = 0; t < f.size(); ++t) {
    if (!std::isfinite(f(t))) {
      throw NumericalError(fmt::format("curve value at sample {} is not finite ({})", t, f(t)));
    }
  }
}

// Running extremum of f over [t − before, t + after] ∩ [0, n) by van Herk / Gil–Werman: blocks
// of L = before + after + 1 samples, prefix and suffix extrema inside each block, and the window
// at t is the extremum of one suffix and one prefix value. `better(x, y)` is true when x should
// win (less for erosion, greater for dilation).
template <typename Better>
Eigen::VectorXd running_extremum(const Eigen::Ref<const Eigen::VectorXd>& f, Eigen::Index before,
                                 Eigen::Index after, Better better) {
  const Eigen::Index n = f.size();
  const Eigen::Index length = before + after + 1;
  auto pick = [&](double x, double y) { return better(x, y) ? x : y; };
  Eigen::VectorXd prefix(n), suffix(n);
  for (Eigen::Index start = 0; start < n; start += length) {
    const Eigen::Index end = std::min(n, start + length);  // block [start, end)
    prefix(start) = f(start);
    for (Eigen::Index t = start + 1; t < end; ++t) prefix(t) = pick(f(t), prefix(t - 1));
    suffix(end - 1) = f(end - 1);
    for (Eigen::Index t = end - 2; t >= start; --t) suffix(t) = pick(f(t), suffix(t + 1));
  }
  Eigen::VectorXd out(n);
  // A full window [lo, hi] of L samples meets at most two blocks: the suffix of lo's block and
  // the prefix of hi's (when lo starts a block both are that block, so the pick is still exact).
  // Windows clipped at the left end start at 0, a block start, so prefix(hi) alone is exact; at
  // the right end the window [lo, n − 1] is lo's suffix when both lie in the last block.
  const Eigen::Index left_end = std::min(n, before);
  for (Eigen::Index t = 0; t < left_end; ++t) out(t) = prefix(std::min(n - 1, t + after));
  const Eigen::Index right_start = std::max(left_end, n - after);
  for (Eigen::Index t = left_end; t < right_start; ++t) {
    out(t) = pick(suffix(t - before), prefix(t + after));
  }
  for (Eigen::Index t = right_start; t < n; ++t) {
    const Eigen::Index lo = std::max<Eigen::Index>(0, t - before);
    out(t) = (lo / length == (n - 1) / length) ? suffix(lo) : pick(suffix(lo), prefix(n - 1));
  }
  return out;
}

template <typename Better>
Eigen::VectorXd running_extremum_naive(const Eigen::Ref<const Eigen::VectorXd>& f,
                                       Eigen::Index before, Eigen::Index after, Better better) {
  const Eigen::Index n = f.size();
  Eigen::VectorXd out(n);
  for (Eigen::Index t = 0; t < n; ++t) {
    const Eigen::Index lo = std::max<Eigen::Index>(0, t - before);
    const Eigen::Index hi = std::min<Eigen::Index>(n - 1, t + after);
    double value = f(lo);
    for (Eigen::Index s = lo + 1; s <= hi; ++s) {
      if (better(f(s), value)) value = f(s);
    }
    out(t) = value;
  }
  return out;
}

Eigen::Index origin(int length) { return (length - 1) / 2; }

}  // namespace

Eigen::VectorXd erode(const Eigen::Ref<const Eigen::VectorXd>& f, int length) {
  check(f, length);
  return running_extremum(f, origin(length), length - 1 - origin(length), std::less<double>());
}

Eigen::VectorXd dilate(const Eigen::Ref<const Eigen::VectorXd>& f, int length) {
  check(f, length);
  return running_extremum(f, length - 1 - origin(length), origin(length), std::greater<double>());
}

Eigen::VectorXd opening(const Eigen::Ref<const Eigen::VectorXd>& f, int length) {
  return dilate(erode(f, length), length);
}

Eigen::VectorXd top_hat(const Eigen::Ref<const Eigen::VectorXd>& f, int length) {
  return f - opening(f, length);
}

namespace naive {
Eigen::VectorXd erode(const Eigen::Ref<const Eigen::VectorXd>& f, int length) {
  check(f, length);
  return running_extremum_naive(f, origin(length), length - 1 - origin(length),
                                std::less<double>());
}
Eigen::VectorXd dilate(const Eigen::Ref<const Eigen::VectorXd>& f, int length) {
  check(f, length);
  return running_extremum_naive(f, length - 1 - origin(length), origin(length),
                                std::greater<double>());
}
}  // namespace naive

}  // namespace duet
