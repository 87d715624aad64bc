#include "duet/track/tracking_evaluation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "duet/io/body_model.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/vision/camera_rig.hpp"

namespace duet {

double finite_median(const Eigen::Ref<const Eigen::VectorXd>& values) {
  std::vector<double> finite;
  finite.reserve(static_cast<std::size_t>(values.size()));
  for (const double v : values) {
    if (std::isfinite(v)) finite.push_back(v);
  }
  if (finite.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t half = finite.size() / 2;
  std::nth_element(finite.begin(), finite.begin() + static_cast<std::ptrdiff_t>(half),
                   finite.end());
  const double upper = finite[half];
  if (finite.size() % 2 == 1) return upper;
  const double lower =
      *std::max_element(finite.begin(), finite.begin() + static_cast<std::ptrdiff_t>(half));
  return 0.5 * (lower + upper);
}

double finite_mean(const Eigen::Ref<const Eigen::VectorXd>& values) {
  double sum = 0.0;
  long count = 0;
  for (const double v : values) {
    if (std::isfinite(v)) {
      sum += v;
      ++count;
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : std::numeric_limits<double>::quiet_NaN();
}

Camera default_evaluation_camera(const MotionClip& clip, int width_px) {
  if (clip.frames() == 0) throw DimensionError("evaluation clip frames", 1, 0);
  if (width_px < 4 || width_px % 4 != 0) {
    throw InvalidArgument(
        fmt::format("evaluation camera: width must be a positive multiple of 4, got {}", width_px));
  }
  const auto mapping = find_vertex_mapping(clip.point_names);
  if (!mapping) {
    throw InvalidArgument("evaluation camera: the clip's points match no body-vertex mapping");
  }
  const MotionClip vertices = body_vertices(clip, *mapping);
  const Eigen::Index pelvis = vertices.index_of("pelvis");
  if (pelvis < 0) throw InvalidArgument("evaluation camera: the clip has no pelvis vertex");
  Eigen::Vector3d mean_root = Eigen::Vector3d::Zero();
  long count = 0;
  for (Eigen::Index f = 0; f < vertices.frames(); ++f) {
    const Eigen::Vector3d p = vertices.point(f, pelvis);
    if (p.allFinite()) {
      mean_root += p;
      ++count;
    }
  }
  if (count == 0) throw NumericalError("evaluation camera: the pelvis is missing in every frame");
  mean_root /= static_cast<double>(count);
  // The facing at frame 0 is the world image of +Z under the inverse normalisation.
  const SceneTransform world_from_body = normalising_transform(clip).inverse();
  const Eigen::Vector3d facing = world_from_body.rotation * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d side =
      Eigen::AngleAxisd(std::numbers::pi / 4.0, Eigen::Vector3d::UnitY()) * facing;
  const Eigen::Vector3d target(mean_root.x(), 900.0, mean_root.z());
  Eigen::Vector3d centre = target + 4000.0 * Eigen::Vector3d(side.x(), 0.0, side.z()).normalized();
  centre.y() = 1500.0;
  return look_at_camera(width_px, width_px * 3 / 4, 300.0 * width_px / 320.0, centre, target);
}

TrackingEvaluation evaluate_tracking(const MotionClip& clip, const Camera& camera,
                                     const MotionModel& model,
                                     const BodyTrackerOptions& tracker_options,
                                     const SyntheticTrackingOptions& options,
                                     const TrackingProgress& progress) {
  if (clip.point_names != model.points) {
    throw InvalidArgument(fmt::format(
        "tracking evaluation: the motion's {} points are not the model's {} (same names, same "
        "order needed)",
        clip.point_names.size(), model.points.size()));
  }
  if (clip.frames() == 0) throw DimensionError("tracking evaluation frames", 1, 0);
  const Eigen::Index frames = options.max_frames > 0
                                  ? std::min<Eigen::Index>(clip.frames(), options.max_frames)
                                  : clip.frames();
  const auto mapping = find_vertex_mapping(clip.point_names);
  if (!mapping) {
    throw InvalidArgument("tracking evaluation: the motion's points match no body-vertex mapping");
  }

  TrackingEvaluation result;
  result.truth_vertices = body_vertices(slice_frames(clip, 0, frames), *mapping);
  result.estimated_vertices = result.truth_vertices;
  result.estimated_vertices.positions_mm.setConstant(std::numeric_limits<double>::quiet_NaN());

  BodyTracker tracker(camera, model, tracker_options);
  const BodyRenderer renderer(camera);
  tracker.initialise(tracker.state_from_pose(clip.positions_mm.row(0).transpose()));

  std::mt19937_64 noise_rng(options.noise_seed);
  std::vector<TruncatedCone> cones;
  const ShadingOptions shading;
  // The estimate's columns in the truth clip's vertex order (only present vertices are kept).
  std::vector<int> vertex_of_column;
  for (const auto& name : result.truth_vertices.point_names) {
    const auto& names = body_vertex_names();
    vertex_of_column.push_back(
        static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin()));
  }
  // The floor body and the estimate moved onto the true pelvis, in the same layout, so one
  // error function (mean_vertex_error_mm) scores all three.
  MotionClip floor_vertices = result.estimated_vertices;
  MotionClip aligned_vertices = result.estimated_vertices;
  result.root_error_mm.resize(frames);
  result.estimate_energy.resize(frames);
  result.floor_energy.resize(frames);
  const auto& vertex_names = body_vertex_names();
  const int pelvis = static_cast<int>(
      std::find(vertex_names.begin(), vertex_names.end(), "pelvis") - vertex_names.begin());
  const auto store = [&](MotionClip& into, Eigen::Index f, const BodyVertexMatrix& vertices) {
    for (std::size_t c = 0; c < vertex_of_column.size(); ++c) {
      into.positions_mm.row(f).segment<3>(3 * static_cast<Eigen::Index>(c)) =
          vertices.col(vertex_of_column[c]).transpose();
    }
  };
  for (Eigen::Index f = 0; f < frames; ++f) {
    body_cones(body_vertex_matrix(result.truth_vertices, f), tracker_options.body_size, cones);
    RenderedBody rendered = renderer.shade(cones, shading);
    if (options.noise_flip_probability > 0.0 || options.noise_blur_sigma_px > 0.0) {
      add_silhouette_noise(rendered.mask, options.noise_flip_probability,
                           options.noise_blur_sigma_px, noise_rng);
    }
    const TrackingObservation observation =
        make_observation(options.edges_from_shaded_frame ? rendered.colour : cv::Mat(),
                         rendered.mask, options.observation);
    const auto start = std::chrono::steady_clock::now();
    const TrackedFrame tracked = tracker.track(observation);
    result.seconds_tracking +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.evaluations += tracked.report.evaluations;
    store(result.estimated_vertices, f, tracked.vertices_mm);
    const BodyState floor_state = tracker.state_from_pose(clip.positions_mm.row(f).transpose());
    store(floor_vertices, f, tracker.world_vertices(floor_state));
    result.floor_energy[f] = tracker.energy(floor_state, observation);
    result.estimate_energy[f] = tracker.energy(tracked.state, observation);
    const Eigen::Vector3d offset =
        body_vertex_matrix(result.truth_vertices, f).col(pelvis) - tracked.vertices_mm.col(pelvis);
    result.root_error_mm[f] =
        offset.allFinite() ? offset.norm() : std::numeric_limits<double>::quiet_NaN();
    store(aligned_vertices, f, tracked.vertices_mm.colwise() + offset);
    if (progress) progress(static_cast<long>(f + 1), static_cast<long>(frames));
  }
  result.error_mm = mean_vertex_error_mm(result.estimated_vertices, result.truth_vertices);
  result.floor_error_mm = mean_vertex_error_mm(floor_vertices, result.truth_vertices);
  result.pose_error_mm = mean_vertex_error_mm(aligned_vertices, result.truth_vertices);
  result.mean_error_mm = finite_mean(result.error_mm);
  result.median_error_mm = finite_median(result.error_mm);
  return result;
}

}  // namespace duet
