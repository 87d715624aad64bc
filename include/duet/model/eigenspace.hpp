// PCA eigenmodel Θ = (μ, U, Λ) of pose vectors: fit on frames pooled from several clips, keep
// the smallest k holding a share of the energy (thesis 90 % → k = 7), project y = Uᵀ(x − μ) and
// reconstruct x = μ + U y (thesis §4.3.1, eqs. 4.3.2–4.3.5).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace duet {

/// How many components to keep: `dims` when set (1 ≤ dims ≤ rank limit), otherwise the smallest
/// k whose cumulative eigenvalue share reaches `energy` (0 < energy ≤ 1).
struct EigenspaceOptions {
  double energy = 0.90;
  std::optional<int> dims;

  /// Every problem ("energy share must be in (0, 1], got 2"): energy in (0, 1], dims ≥ 1 when
  /// set (the rank limit depends on the data: Eigenspace::fit checks it).
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "eigenspace options: …" listing every problem.
  void validate() const;
};

/// Smallest k (1-based count) with energy_curve[k − 1] ≥ energy − 1e-12 (the slack absorbs the
/// rounding of the cumulative sum, so an exact share like 0.9 of hand-made eigenvalues counts).
/// `energy_curve` is non-decreasing and ends at 1. Throws InvalidArgument for energy ∉ (0, 1].
int dims_for_energy(const Eigen::Ref<const Eigen::VectorXd>& energy_curve, double energy);

/// A fitted eigenspace. Layout: `mean` μ is D (the pose-vector length, e.g. 3 × points, in mm);
/// `basis` U is D × k with orthonormal columns (the kept eigenvectors, column j for the j-th
/// largest eigenvalue; its sign is fixed so the component of largest magnitude is positive);
/// `eigenvalues` Λ holds every computed covariance eigenvalue (D of them when D ≤ N, else N;
/// mm², descending, ≥ 0), not only the kept ones; `energy_curve(j)` = Σ_{i≤j} Λ_i / Σ Λ. Covariance
/// is normalised by N − 1 (the sample covariance).
///
/// Degenerate data: one frame, or frames all equal (zero total variance), has no principal
/// direction, so fit() throws NumericalError saying so — a motion model of a motionless
/// body cannot be trained. A constant *dimension* among varying ones is fine (its eigenvalue
/// is 0 and it is never kept before the varying ones).
class Eigenspace {
 public:
  Eigenspace() = default;
  /// Fits on the rows of `frames` (N × D). Throws NumericalError for non-finite values (naming
  /// the first frame and dimension), fewer than 2 frames or zero total variance;
  /// InvalidArgument for bad options.
  static Eigenspace fit(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                        const EigenspaceOptions& options = {});

  /// Builds from parts (e.g. a loaded file). Throws DimensionError on inconsistent sizes.
  Eigenspace(Eigen::VectorXd mean, Eigen::MatrixXd basis, Eigen::VectorXd eigenvalues);

  Eigen::Index input_dims() const { return mean_.size(); }
  Eigen::Index dims() const { return basis_.cols(); }
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::MatrixXd& basis() const { return basis_; }
  const Eigen::VectorXd& eigenvalues() const { return eigenvalues_; }
  Eigen::VectorXd energy_curve() const;
  /// Share of the energy held by the kept components.
  double kept_energy() const;

  /// y = Uᵀ(x − μ) of one frame (D → k). DimensionError if x has the wrong size.
  Eigen::VectorXd project(const Eigen::Ref<const Eigen::VectorXd>& frame) const;
  /// Rows are frames: N × D → N × k.
  Eigen::MatrixXd project_frames(const Eigen::Ref<const Eigen::MatrixXd>& frames) const;
  /// x = μ + U y of one reduced vector (k → D).
  Eigen::VectorXd reconstruct(const Eigen::Ref<const Eigen::VectorXd>& reduced) const;
  /// Rows are reduced frames: N × k → N × D.
  Eigen::MatrixXd reconstruct_frames(const Eigen::Ref<const Eigen::MatrixXd>& reduced) const;

  /// {"mean": [...], "basis": matrix, "eigenvalues": [...]} via the model_file helpers.
  nlohmann::json to_json() const;
  /// `source` names the file for error messages. ParseError on missing keys or bad shapes.
  static Eigenspace from_json(const nlohmann::json& j, const std::string& source = "model");

 private:
  Eigen::VectorXd mean_;
  Eigen::MatrixXd basis_;
  Eigen::VectorXd eigenvalues_;
};

}  // namespace duet
