// The model pictures of thesis Figs. 4.8/4.11, 5.6 and 7.10–7.11 (docs/model.md §Pictures),
// computed from a model; model_pictures.hpp says what each holds.
#include "duet/model/model_pictures.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "duet/io/error.hpp"
#include "duet/model/model_file.hpp"

namespace duet {
namespace {

template <typename Index>
nlohmann::json index_json(const std::vector<Index>& values) {
  nlohmann::json out = nlohmann::json::array();
  for (const Index v : values) out.push_back(static_cast<long>(v));
  return out;
}

}  // namespace

std::vector<Eigen::Vector2d> covariance_ellipse(const Eigen::Vector2d& mean,
                                                const Eigen::Matrix2d& covariance, double sigma,
                                                int points) {
  if (points < 3 || !(sigma > 0.0))
    throw InvalidArgument(fmt::format(
        "an ellipse needs at least 3 outline points and sigma > 0, got {} points and sigma {}",
        points, sigma));
  const double scale = covariance.cwiseAbs().maxCoeff();
  if (!covariance.allFinite() ||
      std::abs(covariance(0, 1) - covariance(1, 0)) > 1e-9 * std::max(scale, 1e-300))
    throw NumericalError(fmt::format("the 2 × 2 covariance [{}, {}; {}, {}] is not symmetric",
                                     covariance(0, 0), covariance(0, 1), covariance(1, 0),
                                     covariance(1, 1)));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(covariance);
  Eigen::Vector2d lambda = solver.eigenvalues();  // ascending
  // Rounding can make a singular covariance's small eigenvalue slightly negative.
  if (lambda(0) < -1e-9 * std::max(scale, 1e-300))
    throw NumericalError(fmt::format(
        "the 2 × 2 covariance [{}, {}; {}, {}] has a negative eigenvalue {}", covariance(0, 0),
        covariance(0, 1), covariance(1, 0), covariance(1, 1), lambda(0)));
  lambda = lambda.cwiseMax(0.0);
  Eigen::Vector2d major = solver.eigenvectors().col(1);
  // The eigenvector's sign is arbitrary: fix it (largest component positive) so the outline
  // starts at the same end every time, and take the minor axis a quarter turn on from it.
  if (major(std::abs(major(0)) >= std::abs(major(1)) ? 0 : 1) < 0) major = -major;
  const Eigen::Vector2d minor(-major(1), major(0));
  const double a = sigma * std::sqrt(lambda(1));
  const double b = sigma * std::sqrt(lambda(0));
  std::vector<Eigen::Vector2d> outline;
  outline.reserve(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    const double theta = 2.0 * std::numbers::pi * i / points;
    outline.push_back(mean + a * std::cos(theta) * major + b * std::sin(theta) * minor);
  }
  return outline;
}

std::vector<StateTransition> transitions_above(const Eigen::Ref<const Eigen::MatrixXd>& transition,
                                               double threshold) {
  std::vector<StateTransition> out;
  for (Eigen::Index i = 0; i < transition.rows(); ++i)
    for (Eigen::Index j = 0; j < transition.cols(); ++j)
      if (i != j && transition(i, j) > threshold) out.push_back({i, j, transition(i, j)});
  return out;
}

std::vector<std::string> ModelPictureOptions::problems() const {
  std::vector<std::string> p;
  if (!(sigma > 0.0 && std::isfinite(sigma)))
    p.push_back(fmt::format("sigma must be finite and > 0, got {}", sigma));
  if (!(transition_threshold >= 0.0 && transition_threshold < 1.0))
    p.push_back(
        fmt::format("transition threshold must be in [0, 1), got {}", transition_threshold));
  if (outline_points < 3)
    p.push_back(fmt::format("outline points must be ≥ 3, got {}", outline_points));
  if (max_points < 1) p.push_back(fmt::format("max points must be ≥ 1, got {}", max_points));
  return p;
}

void ModelPictureOptions::validate() const { throw_problems("model pictures", problems()); }

ModelPictures model_pictures(const Eigenspace& space, const GaussianHmm& hmm,
                             std::span<const Eigen::MatrixXd> reduced_sequences,
                             const ModelPictureOptions& options) {
  options.validate();
  if (space.dims() != hmm.dims())
    throw DimensionError("the HMM's dimension (the eigenspace's kept dimensions)", space.dims(),
                         hmm.dims());
  ModelPictures p;
  p.sigma = options.sigma;
  p.transition_threshold = options.transition_threshold;
  p.states = hmm.states();
  p.dims = hmm.dims();
  const Eigen::VectorXd energy = space.energy_curve();
  p.energy_curve.assign(energy.data(), energy.data() + energy.size());
  p.kept_energy = space.kept_energy();
  p.transition = hmm.transition();
  p.transitions = transitions_above(p.transition, options.transition_threshold);

  // The first two coordinates of a reduced vector (0 for the second of a 1-D model).
  const auto plane = [&](const auto& v) { return Eigen::Vector2d(v(0), p.dims > 1 ? v(1) : 0.0); };
  for (Eigen::Index j = 0; j < hmm.states(); ++j) {
    const Gaussian& g = hmm.emission().state(j);
    Eigen::Matrix2d block = Eigen::Matrix2d::Zero();
    block(0, 0) = g.covariance()(0, 0);
    if (p.dims > 1) block = g.covariance().topLeftCorner<2, 2>();
    StateEllipse e;
    e.state = j;
    e.mean = plane(g.mean());
    e.outline = covariance_ellipse(e.mean, block, options.sigma, options.outline_points);
    p.ellipses.push_back(std::move(e));
  }

  for (const Eigen::MatrixXd& sequence : reduced_sequences) {
    if (sequence.cols() != p.dims)
      throw DimensionError("the width of a reduced sequence (the model's dimensions)", p.dims,
                           sequence.cols());
    p.frames_total += sequence.rows();
  }
  const long stride =
      std::max<long>(1, (p.frames_total + options.max_points - 1) / options.max_points);
  long global = 0;
  for (std::size_t s = 0; s < reduced_sequences.size(); ++s) {
    const Eigen::MatrixXd& sequence = reduced_sequences[s];
    if (sequence.rows() == 0) continue;
    const ViterbiPath path = hmm.viterbi(sequence);
    for (Eigen::Index t = 0; t < sequence.rows(); ++t, ++global) {
      if (global % stride != 0) continue;
      p.points.push_back(plane(sequence.row(t)));
      p.point_state.push_back(path.states(t));
      p.point_sequence.push_back(static_cast<Eigen::Index>(s));
      p.point_frame.push_back(t);
    }
  }
  return p;
}

ModelPictures model_pictures(const MotionModel& model, std::span<const MotionClip> clips,
                             const ModelPictureOptions& options) {
  std::vector<Eigen::MatrixXd> reduced;
  reduced.reserve(clips.size());
  for (const MotionClip& clip : clips) {
    if (clip.positions_mm.cols() != model.eigenspace.input_dims())
      throw DimensionError("coordinates of a clip for the model (3 × its points)",
                           model.eigenspace.input_dims(), clip.positions_mm.cols());
    reduced.push_back(model.eigenspace.project_frames(poses_in_frame(clip, model.frame)));
  }
  ModelPictures p = model_pictures(model.eigenspace, model.hmm, reduced, options);
  p.label = "motion model";
  return p;
}

ModelPictures model_pictures(const DualHmm& model, const ModelPictureOptions& options) {
  const DualHmmParts& parts = model.parts();
  // The dual model shares π and A between A and B; with A's emissions it is an ordinary HMM
  // in A's eigenspace, which is what the thesis draws for one person.
  const GaussianHmm hmm_a(parts.initial, parts.transition, parts.emission_a);
  const std::vector<Eigen::MatrixXd> sequences{parts.a_reduced};
  ModelPictures p = model_pictures(parts.eigenspace_a, hmm_a, sequences, options);
  p.label = "dual model, person A";
  return p;
}

nlohmann::json ModelPictures::to_json() const {
  nlohmann::json xs = nlohmann::json::array(), ys = nlohmann::json::array();
  for (const auto& q : points) {
    xs.push_back(q.x());
    ys.push_back(q.y());
  }
  nlohmann::json ellipse_list = nlohmann::json::array();
  for (const StateEllipse& e : ellipses) {
    nlohmann::json ex = nlohmann::json::array(), ey = nlohmann::json::array();
    for (const auto& q : e.outline) {
      ex.push_back(q.x());
      ey.push_back(q.y());
    }
    ellipse_list.push_back(
        {{"state", e.state}, {"mean", {e.mean.x(), e.mean.y()}}, {"x", ex}, {"y", ey}});
  }
  nlohmann::json transition_list = nlohmann::json::array();
  for (const StateTransition& t : transitions)
    transition_list.push_back({{"from", t.from}, {"to", t.to}, {"p", t.probability}});
  nlohmann::json matrix = nlohmann::json::array();
  for (Eigen::Index i = 0; i < transition.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < transition.cols(); ++j) row.push_back(transition(i, j));
    matrix.push_back(std::move(row));
  }
  return {{"label", label},
          {"sigma", sigma},
          {"transition_threshold", transition_threshold},
          {"states", states},
          {"dims", dims},
          {"energy_curve", values_or_null_json(energy_curve)},
          {"kept_energy", kept_energy},
          {"frames_total", frames_total},
          {"points",
           {{"x", xs},
            {"y", ys},
            {"state", index_json(point_state)},
            {"sequence", index_json(point_sequence)},
            {"frame", index_json(point_frame)}}},
          {"ellipses", ellipse_list},
          {"transitions", transition_list},
          {"transition_matrix", matrix}};
}

}  // namespace duet
