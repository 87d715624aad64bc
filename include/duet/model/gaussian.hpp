// A multivariate Gaussian kept through its Cholesky factor (never an explicit inverse), with
// the one named covariance regulariser every model uses (docs/model.md §HMM: covariances are kept
// positive definite by a floor on eigenvalues).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace duet {

enum class CovarianceType { Full, Diagonal };

/// Options of the covariance regulariser. Eigenvalues of a fitted covariance are raised to at
/// least `eigenvalue_floor` (absolute, in squared data units) and to at least
/// `relative_floor` × the largest eigenvalue, so a state fitted to identical frames or a
/// constant dimension stays positive definite.
struct CovarianceFloor {
  double eigenvalue_floor = 1e-6;
  double relative_floor = 1e-9;
};

/// Returns the covariance with its eigenvalues floored (symmetrised first). For a diagonal
/// covariance the floor is applied to the diagonal entries.
Eigen::MatrixXd regularised_covariance(const Eigen::Ref<const Eigen::MatrixXd>& covariance,
                                       CovarianceType type, const CovarianceFloor& floor);

/// N(μ, Σ) in d dimensions. Invariant: Σ is symmetric positive definite and `cholesky_` holds
/// its lower factor L (Σ = L Lᵀ); log_norm_ = −½(d log 2π + log|Σ|).
class Gaussian {
 public:
  Gaussian() = default;
  /// Throws NumericalError if Σ is not positive definite (regularise it first).
  Gaussian(Eigen::VectorXd mean, Eigen::MatrixXd covariance);

  Eigen::Index dims() const { return mean_.size(); }
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::MatrixXd& covariance() const { return covariance_; }
  /// Lower Cholesky factor L of Σ.
  const Eigen::MatrixXd& cholesky_lower() const { return lower_; }
  double log_determinant() const { return log_det_; }

  /// log N(x; μ, Σ) of one point.
  double log_density(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// log-densities of many points: rows of `frames` are points; writes frames.rows() values.
  void log_density(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                   Eigen::Ref<Eigen::VectorXd> out) const;
  /// Squared Mahalanobis distance (x − μ)ᵀ Σ⁻¹ (x − μ).
  double mahalanobis_squared(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Squared Mahalanobis distance of u − v under this Σ: (u − v)ᵀ Σ⁻¹ (u − v).
  double mahalanobis_squared(const Eigen::Ref<const Eigen::VectorXd>& u,
                             const Eigen::Ref<const Eigen::VectorXd>& v) const;

  /// Weighted maximum-likelihood fit: rows of `frames` are points, `weights` ≥ 0 with a
  /// positive sum. The covariance is regularised with `floor`. Throws NumericalError when the
  /// weights sum to zero.
  static Gaussian fit(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                      const Eigen::Ref<const Eigen::VectorXd>& weights, CovarianceType type,
                      const CovarianceFloor& floor);

 private:
  Eigen::VectorXd mean_;
  Eigen::MatrixXd covariance_;
  Eigen::MatrixXd lower_;
  double log_det_ = 0.0;
  double log_norm_ = 0.0;
};

}  // namespace duet
