#include "duet/model/eigenspace.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <vector>

#include "duet/io/error.hpp"
#include "duet/model/model_file.hpp"

namespace duet {
namespace {

// Frames that differ from their mean by less than this share of their magnitude are treated
// as identical: the mean of equal values need not reproduce them exactly in floating point,
// so "zero variance" has to be judged against rounding, not against exact zero.
constexpr double kRelativeVariationFloor = 1e-12;

void check_finite(const Eigen::Ref<const Eigen::MatrixXd>& frames) {
  if (frames.allFinite()) return;
  for (Eigen::Index t = 0; t < frames.rows(); ++t) {
    for (Eigen::Index d = 0; d < frames.cols(); ++d) {
      if (!std::isfinite(frames(t, d))) {
        throw NumericalError(
            fmt::format("cannot fit an eigenspace: frame {} dimension {} is {} (fill gaps first)",
                        t, d, frames(t, d)));
      }
    }
  }
}

// Makes each column's largest-magnitude component positive (the first such on ties), so a fit
// is reproducible whatever sign the solver happened to return.
void fix_signs(Eigen::MatrixXd& vectors) {
  for (Eigen::Index j = 0; j < vectors.cols(); ++j) {
    Eigen::Index largest = 0;
    vectors.col(j).cwiseAbs().maxCoeff(&largest);
    if (vectors(largest, j) < 0.0) vectors.col(j) = -vectors.col(j);
  }
}

// Σ_{i≤j} v_i / Σ v: the energy curve (thesis Fig. 5.6). All zeros when Σ v = 0.
Eigen::VectorXd cumulative_share(const Eigen::VectorXd& values) {
  Eigen::VectorXd curve(values.size());
  double sum = 0.0;
  for (Eigen::Index i = 0; i < values.size(); ++i) curve(i) = (sum += values(i));
  return sum > 0.0 ? Eigen::VectorXd(curve / sum) : curve;
}

}  // namespace

int dims_for_energy(const Eigen::Ref<const Eigen::VectorXd>& energy_curve, double energy) {
  if (!(energy > 0.0 && energy <= 1.0)) {
    throw InvalidArgument(fmt::format("energy share must be in (0, 1], got {}", energy));
  }
  for (Eigen::Index k = 0; k < energy_curve.size(); ++k) {
    if (energy_curve(k) >= energy - 1e-12) return static_cast<int>(k + 1);
  }
  return static_cast<int>(energy_curve.size());
}

Eigenspace::Eigenspace(Eigen::VectorXd mean, Eigen::MatrixXd basis, Eigen::VectorXd eigenvalues)
    : mean_(std::move(mean)), basis_(std::move(basis)), eigenvalues_(std::move(eigenvalues)) {
  if (basis_.rows() != mean_.size()) {
    throw DimensionError("eigenspace basis rows (pose-vector length)", mean_.size(), basis_.rows());
  }
  if (eigenvalues_.size() < basis_.cols()) {
    throw DimensionError("eigenspace eigenvalues (at least the kept dimensions)", basis_.cols(),
                         eigenvalues_.size());
  }
}

std::vector<std::string> EigenspaceOptions::problems() const {
  std::vector<std::string> p;
  if (!(energy > 0.0 && energy <= 1.0))
    p.push_back(fmt::format("energy share must be in (0, 1], got {}", energy));
  if (dims && *dims < 1) p.push_back(fmt::format("dims must be at least 1, got {}", *dims));
  return p;
}

void EigenspaceOptions::validate() const { throw_problems("eigenspace options", problems()); }

Eigenspace Eigenspace::fit(const Eigen::Ref<const Eigen::MatrixXd>& frames,
                           const EigenspaceOptions& options) {
  options.validate();

  const Eigen::Index n = frames.rows();
  const Eigen::Index d = frames.cols();
  if (d == 0) throw NumericalError("cannot fit an eigenspace: frames have no dimensions");
  if (n < 2) {
    throw NumericalError(
        fmt::format("cannot fit an eigenspace on {} frame(s): at least 2 frames are needed", n));
  }
  check_finite(frames);

  const Eigen::VectorXd mean = frames.colwise().mean().transpose();
  const Eigen::MatrixXd centred = frames.rowwise() - mean.transpose();
  const double scale = std::max(1.0, frames.cwiseAbs().maxCoeff());
  if (centred.cwiseAbs().maxCoeff() <= kRelativeVariationFloor * scale) {
    throw NumericalError(fmt::format(
        "cannot fit an eigenspace: all {} frames are identical (zero total variance)", n));
  }

  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;
  const double denominator = static_cast<double>(n - 1);
  if (d <= n) {
    // D × D covariance is the cheaper route when there are more frames than dimensions.
    const Eigen::MatrixXd covariance = (centred.transpose() * centred) / denominator;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(covariance);
    if (solver.info() != Eigen::Success) {
      throw NumericalError("eigenspace: eigen-decomposition of the covariance failed");
    }
    values = solver.eigenvalues().reverse();
    vectors = solver.eigenvectors().rowwise().reverse();
  } else {
    // Fewer frames than dimensions: the thin SVD of the centred data avoids the D × D matrix.
    Eigen::BDCSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinV);
    values = svd.singularValues().array().square() / denominator;
    vectors = svd.matrixV();
  }
  values = values.cwiseMax(0.0);  // rounding can leave tiny negative eigenvalues
  fix_signs(vectors);

  const Eigen::VectorXd curve = cumulative_share(values);
  int k = 0;
  if (options.dims) {
    if (*options.dims > values.size()) {
      throw InvalidArgument(
          fmt::format("dims {} exceeds the {} principal components {} frames of {} dimensions have",
                      *options.dims, values.size(), n, d));
    }
    k = *options.dims;
  } else {
    k = dims_for_energy(curve, options.energy);
  }
  return Eigenspace(mean, vectors.leftCols(k), values);
}

Eigen::VectorXd Eigenspace::energy_curve() const { return cumulative_share(eigenvalues_); }

double Eigenspace::kept_energy() const {
  if (dims() == 0) return 0.0;
  return energy_curve()(dims() - 1);
}

Eigen::VectorXd Eigenspace::project(const Eigen::Ref<const Eigen::VectorXd>& frame) const {
  if (frame.size() != input_dims()) {
    throw DimensionError("eigenspace projection: pose-vector length", input_dims(), frame.size());
  }
  return basis_.transpose() * (frame - mean_);
}

Eigen::MatrixXd Eigenspace::project_frames(const Eigen::Ref<const Eigen::MatrixXd>& frames) const {
  if (frames.cols() != input_dims()) {
    throw DimensionError("eigenspace projection: pose-vector length", input_dims(), frames.cols());
  }
  return (frames.rowwise() - mean_.transpose()) * basis_;
}

Eigen::VectorXd Eigenspace::reconstruct(const Eigen::Ref<const Eigen::VectorXd>& reduced) const {
  if (reduced.size() != dims()) {
    throw DimensionError("eigenspace reconstruction: reduced dimensions", dims(), reduced.size());
  }
  return mean_ + basis_ * reduced;
}

Eigen::MatrixXd Eigenspace::reconstruct_frames(
    const Eigen::Ref<const Eigen::MatrixXd>& reduced) const {
  if (reduced.cols() != dims()) {
    throw DimensionError("eigenspace reconstruction: reduced dimensions", dims(), reduced.cols());
  }
  return (reduced * basis_.transpose()).rowwise() + mean_.transpose();
}

nlohmann::json Eigenspace::to_json() const {
  return {{"mean", vector_to_json(mean_)},
          {"basis", matrix_to_json(basis_)},
          {"eigenvalues", vector_to_json(eigenvalues_)}};
}

Eigenspace Eigenspace::from_json(const nlohmann::json& j, const std::string& source) {
  for (const char* key : {"mean", "basis", "eigenvalues"}) {
    if (!j.is_object() || !j.contains(key)) {
      throw ParseError(source, {}, fmt::format("eigenspace: missing \"{}\"", key));
    }
  }
  Eigen::VectorXd mean = vector_from_json(j.at("mean"), "eigenspace.mean", source);
  Eigen::MatrixXd basis = matrix_from_json(j.at("basis"), "eigenspace.basis", source);
  Eigen::VectorXd values = vector_from_json(j.at("eigenvalues"), "eigenspace.eigenvalues", source);
  if (basis.rows() != mean.size() || values.size() < basis.cols()) {
    throw ParseError(source, {},
                     fmt::format("eigenspace: basis is {}×{} but mean has {} values and "
                                 "eigenvalues {}",
                                 basis.rows(), basis.cols(), mean.size(), values.size()));
  }
  return Eigenspace(std::move(mean), std::move(basis), std::move(values));
}

}  // namespace duet
