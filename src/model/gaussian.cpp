#include "duet/model/gaussian.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>

#include "duet/io/error.hpp"

namespace duet {

Eigen::MatrixXd regularised_covariance(const Eigen::Ref<const Eigen::MatrixXd>& covariance,
                                       CovarianceType type, const CovarianceFloor& floor) {
  const Eigen::Index d = covariance.rows();
  if (type == CovarianceType::Diagonal) {
    Eigen::VectorXd diagonal = covariance.diagonal();
    const double largest = d > 0 ? diagonal.maxCoeff() : 0.0;
    const double lower = std::max(floor.eigenvalue_floor, floor.relative_floor * largest);
    diagonal = diagonal.cwiseMax(lower);
    return diagonal.asDiagonal();
  }
  const Eigen::MatrixXd symmetric = 0.5 * (covariance + covariance.transpose());
  // Fast exit without the eigen-decomposition: the largest eigenvalue is at most the trace (Σ is
  // positive semi-definite when this succeeds), so if Σ − 2·max(floor, relative·trace)·I has a
  // Cholesky factor every eigenvalue is above the floor and the matrix would be returned as it
  // is anyway. The factor 2 leaves room for rounding in the factorisation.
  if (d > 0) {
    const double trace = symmetric.trace();
    const double bound = std::max(floor.eigenvalue_floor, floor.relative_floor * trace);
    if (std::isfinite(trace) && trace > 0.0) {
      Eigen::LLT<Eigen::MatrixXd> shifted(symmetric -
                                          2.0 * bound * Eigen::MatrixXd::Identity(d, d));
      if (shifted.info() == Eigen::Success) return symmetric;
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(symmetric);
  Eigen::VectorXd values = solver.eigenvalues();
  const double largest = d > 0 ? values.maxCoeff() : 0.0;
  const double lower = std::max(floor.eigenvalue_floor, floor.relative_floor * largest);
  if (values.minCoeff() >= lower) return symmetric;
  values = values.cwiseMax(lower);
  Eigen::MatrixXd result =
      solver.eigenvectors() * values.asDiagonal() * solver.eigenvectors().transpose();
  return 0.5 * (result + result.transpose());
}

Gaussian::Gaussian(Eigen::VectorXd mean, Eigen::MatrixXd covariance)
    : mean_(std::move(mean)), covariance_(std::move(covariance)) {
  const Eigen::Index d = mean_.size();
  if (covariance_.rows() != d || covariance_.cols() != d) {
    throw DimensionError("Gaussian covariance size", d, covariance_.rows());
  }
  Eigen::LLT<Eigen::MatrixXd> llt(covariance_);
  if (llt.info() != Eigen::Success) {
    throw NumericalError("Gaussian covariance is not positive definite");
  }
  lower_ = llt.matrixL();
  log_det_ = 2.0 * lower_.diagonal().array().log().sum();
  log_norm_ = -0.5 * (static_cast<double>(d) * std::log(2.0 * std::numbers::pi) + log_det_);
}

double Gaussian::mahalanobis_squared(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  return mahalanobis_squared(x, mean_);
}

double Gaussian::mahalanobis_squared(const Eigen::Ref<const Eigen::VectorXd>& u,
                                     const Eigen::Ref<const Eigen::VectorXd>& v) const {
  const Eigen::VectorXd z = lower_.triangularView<Eigen::Lower>().solve(u - v);
  return z.squaredNorm();
}

double Gaussian::log_density(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  return log_norm_ - 0.5 * mahalanobis_squared(x);
}

void Gaussian::log_density(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                           Eigen::Ref<Eigen::VectorXd> out) const {
  // One triangular solve for all frames: Z = L⁻¹ (X − μ)ᵀ, column per frame.
  Eigen::MatrixXd centred = (frames.rowwise() - mean_.transpose()).transpose();
  lower_.triangularView<Eigen::Lower>().solveInPlace(centred);
  out = (log_norm_ - 0.5 * centred.colwise().squaredNorm().array()).transpose();
}

Gaussian Gaussian::fit(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                       const Eigen::Ref<const Eigen::VectorXd>& weights, CovarianceType type,
                       const CovarianceFloor& floor) {
  const double total = weights.sum();
  if (!(total > 0.0) || !std::isfinite(total)) {
    throw NumericalError(fmt::format("cannot fit a Gaussian: weights sum to {}", total));
  }
  const Eigen::VectorXd mean = (frames.transpose() * weights) / total;
  const Eigen::MatrixXd centred = frames.rowwise() - mean.transpose();
  Eigen::MatrixXd covariance;
  if (type == CovarianceType::Diagonal) {
    const Eigen::VectorXd variance =
        (centred.array().square().colwise() * weights.array()).colwise().sum().transpose() / total;
    covariance = variance.asDiagonal();
  } else {
    covariance = (centred.transpose() * weights.asDiagonal() * centred) / total;
  }
  return Gaussian(mean, regularised_covariance(covariance, type, floor));
}

}  // namespace duet
