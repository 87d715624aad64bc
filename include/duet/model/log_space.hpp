// Log-space arithmetic shared by every probabilistic stage (STYLE.md "Numerics"): one
// log-sum-exp, shifted by the maximum and safe when every term is −∞.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace duet {

inline constexpr double kLogZero = -std::numeric_limits<double>::infinity();

/// log Σ exp(v_i); −∞ for an empty vector or when every v_i is −∞.
template <typename Derived>
double log_sum_exp(const Eigen::DenseBase<Derived>& v) {
  if (v.size() == 0) return kLogZero;
  const double m = v.maxCoeff();
  if (m == kLogZero) return kLogZero;
  return m + std::log((v.derived().array() - m).exp().sum());
}

/// log(exp(a) + exp(b)), safe at −∞.
inline double log_add(double a, double b) {
  if (a == kLogZero) return b;
  if (b == kLogZero) return a;
  return a > b ? a + std::log1p(std::exp(b - a)) : b + std::log1p(std::exp(a - b));
}

}  // namespace duet
