#include "duet/track/tracking_evaluation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "duet/body/body_model.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/render/synthetic_footage.hpp"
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
  return evaluation_camera(clip, EvaluationView{}, width_px);
}

Camera evaluation_camera(const MotionClip& clip, const EvaluationView& view, int width_px) {
  if (clip.frames() == 0) throw DimensionError("evaluation clip frames", 1, 0);
  if (width_px < 4 || width_px % 4 != 0) {
    throw InvalidArgument(
        fmt::format("evaluation camera: width must be a positive multiple of 4, got {}", width_px));
  }
  if (!(view.distance_mm > 0.0) || !std::isfinite(view.azimuth_deg) ||
      !std::isfinite(view.height_mm) || !std::isfinite(view.aim_height_mm)) {
    throw InvalidArgument(fmt::format(
        "evaluation camera: distance must be positive and the angles and heights finite, got "
        "azimuth {}°, distance {} mm, height {} mm, aim {} mm",
        view.azimuth_deg, view.distance_mm, view.height_mm, view.aim_height_mm));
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
      Eigen::AngleAxisd(view.azimuth_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitY()) *
      facing;
  const Eigen::Vector3d target(mean_root.x(), view.aim_height_mm, mean_root.z());
  Eigen::Vector3d centre =
      target + view.distance_mm * Eigen::Vector3d(side.x(), 0.0, side.z()).normalized();
  centre.y() = view.height_mm;
  return look_at_camera(width_px, width_px * 3 / 4, 300.0 * width_px / 320.0, centre, target);
}

bool BodyVariation::is_identity() const {
  return stature_mm == 0.0 && leg_scale == 1.0 && arm_scale == 1.0 &&
         std::all_of(radius_scale.begin(), radius_scale.end(), [](double r) { return r == 1.0; });
}

BodyVariation random_body_variation(std::uint64_t seed, const BodyVariationRanges& ranges) {
  if (!(ranges.stature_min_mm > 0.0 && ranges.stature_max_mm >= ranges.stature_min_mm) ||
      !(ranges.limb_range >= 0.0 && ranges.limb_range < 1.0) ||
      !(ranges.radius_range >= 0.0 && ranges.radius_range < 1.0)) {
    throw InvalidArgument(fmt::format(
        "body variation: want 0 < stature min ≤ max and ranges in [0, 1), got {}–{} mm, limbs ±{}, "
        "radii ±{}",
        ranges.stature_min_mm, ranges.stature_max_mm, ranges.limb_range, ranges.radius_range));
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto between = [&](double low, double high) { return low + (high - low) * unit(rng); };
  BodyVariation v;
  v.stature_mm = between(ranges.stature_min_mm, ranges.stature_max_mm);
  v.leg_scale = between(1.0 - ranges.limb_range, 1.0 + ranges.limb_range);
  v.arm_scale = between(1.0 - ranges.limb_range, 1.0 + ranges.limb_range);
  for (double& r : v.radius_scale)
    r = between(1.0 - ranges.radius_range, 1.0 + ranges.radius_range);
  return v;
}

MotionClip vary_body(const MotionClip& vertex_clip, const BodyVariation& variation) {
  if (variation.is_identity()) return vertex_clip;
  if (!(variation.leg_scale > 0.0) || !(variation.arm_scale > 0.0) ||
      !(variation.stature_mm >= 0.0)) {
    throw InvalidArgument(fmt::format(
        "body variation: scales must be positive and the stature ≥ 0, got legs {}, arms {}, "
        "stature {} mm",
        variation.leg_scale, variation.arm_scale, variation.stature_mm));
  }
  const auto index = [&](std::string_view name) {
    const Eigen::Index i = vertex_clip.index_of(std::string(name));
    if (i < 0)
      throw InvalidArgument(fmt::format("body variation: the clip has no '{}' vertex", name));
    return i;
  };
  using Chain = std::array<Eigen::Index, 4>;
  const std::array<Chain, 2> arms{
      Chain{index("left_shoulder"), index("left_elbow"), index("left_wrist"), index("left_hand")},
      Chain{index("right_shoulder"), index("right_elbow"), index("right_wrist"),
            index("right_hand")}};
  const std::array<Chain, 2> legs{
      Chain{index("left_hip"), index("left_knee"), index("left_ankle"), index("left_toe")},
      Chain{index("right_hip"), index("right_knee"), index("right_ankle"), index("right_toe")}};
  const Eigen::Index head = index("head_top");
  const Eigen::Index pelvis = index("pelvis");
  const auto lowest_foot = [&](const MotionClip& c, Eigen::Index f) {
    double lowest = std::numeric_limits<double>::infinity();
    for (const Chain& leg : legs) {
      lowest = std::min({lowest, c.point(f, leg[2]).y(), c.point(f, leg[3]).y()});
    }
    return lowest;
  };
  MotionClip out = vertex_clip;
  for (Eigen::Index f = 0; f < out.frames(); ++f) {
    const auto scale_chain = [&](const Chain& chain, double scale) {
      Eigen::Vector3d previous_old = vertex_clip.point(f, chain[0]);
      Eigen::Vector3d previous_new = previous_old;
      for (std::size_t j = 1; j < chain.size(); ++j) {
        const Eigen::Vector3d old = vertex_clip.point(f, chain[j]);
        const Eigen::Vector3d moved = previous_new + scale * (old - previous_old);
        out.positions_mm.row(f).segment<3>(3 * chain[j]) = moved.transpose();
        previous_old = old;
        previous_new = moved;
      }
    };
    for (const Chain& arm : arms) scale_chain(arm, variation.arm_scale);
    for (const Chain& leg : legs) scale_chain(leg, variation.leg_scale);
    const double lift = lowest_foot(vertex_clip, f) - lowest_foot(out, f);
    for (Eigen::Index p = 0; p < out.points(); ++p) out.positions_mm(f, 3 * p + 1) += lift;
  }
  if (variation.stature_mm > 0.0) {
    const double own = out.point(0, head).y();
    if (!(own > 0.0)) throw NumericalError("body variation: the head top is not above the floor");
    const double scale = variation.stature_mm / own;
    const Eigen::Vector3d pivot(out.point(0, pelvis).x(), 0.0, out.point(0, pelvis).z());
    for (Eigen::Index f = 0; f < out.frames(); ++f) {
      for (Eigen::Index p = 0; p < out.points(); ++p) {
        const Eigen::Vector3d q = pivot + scale * (out.point(f, p) - pivot);
        out.positions_mm.row(f).segment<3>(3 * p) = q.transpose();
      }
    }
  }
  return out;
}

BodySize varied_body_size(const BodySize& base, const BodyVariation& variation) {
  if (variation.is_identity()) return base;
  BodySize size = variation.stature_mm > 0.0 ? default_body_size(variation.stature_mm) : base;
  for (int s = 0; s < kBodySegmentCount; ++s) {
    size.radii_mm[static_cast<std::size_t>(s)].first *=
        variation.radius_scale[static_cast<std::size_t>(s)];
    size.radii_mm[static_cast<std::size_t>(s)].second *=
        variation.radius_scale[static_cast<std::size_t>(s)];
  }
  return size;
}

BodyVariation TrackingCondition::body() const {
  return own_body ? BodyVariation{} : random_body_variation(body_seed);
}

std::vector<TrackingCondition> standard_tracking_conditions() {
  const auto row = [](std::string name, bool own, std::uint64_t seed, double azimuth,
                      double distance, double height, double noise) {
    TrackingCondition c;
    c.name = std::move(name);
    c.own_body = own;
    c.body_seed = seed;
    c.view.azimuth_deg = azimuth;
    c.view.distance_mm = distance;
    c.view.height_mm = height;
    c.noise_flip_probability = noise;
    return c;
  };
  return {row("own-body-oblique", true, 0, 45.0, 4000.0, 1500.0, 0.0),
          row("body1-oblique", false, 1, 45.0, 4000.0, 1500.0, 0.0),
          row("body2-side-level", false, 2, 90.0, 5000.0, 1000.0, 0.0),
          row("body3-high", false, 3, 30.0, 6000.0, 3000.0, 0.0),
          row("body4-behind", false, 4, -120.0, 4500.0, 2000.0, 0.0),
          row("body5-oblique-noise", false, 5, 45.0, 4000.0, 1500.0, 0.02)};
}

std::vector<std::string> BodyVariation::problems() const {
  std::vector<std::string> out;
  if (!(stature_mm >= 0.0) || !std::isfinite(stature_mm))
    out.push_back(fmt::format("stature must be finite and ≥ 0 mm, got {}", stature_mm));
  if (!(leg_scale > 0.0) || !std::isfinite(leg_scale))
    out.push_back(fmt::format("leg scale must be finite and > 0, got {}", leg_scale));
  if (!(arm_scale > 0.0) || !std::isfinite(arm_scale))
    out.push_back(fmt::format("arm scale must be finite and > 0, got {}", arm_scale));
  for (std::size_t s = 0; s < radius_scale.size(); ++s)
    if (!(radius_scale[s] > 0.0) || !std::isfinite(radius_scale[s]))
      out.push_back(
          fmt::format("radius scale {} must be finite and > 0, got {}", s, radius_scale[s]));
  return out;
}

std::vector<std::string> SyntheticTrackingOptions::problems() const {
  std::vector<std::string> out;
  if (!(noise_flip_probability >= 0.0 && noise_flip_probability <= 1.0))
    out.push_back(
        fmt::format("noise flip probability must be in [0, 1], got {}", noise_flip_probability));
  if (!(noise_blur_sigma_px >= 0.0) || !std::isfinite(noise_blur_sigma_px))
    out.push_back(
        fmt::format("noise blur sigma must be finite and ≥ 0 px, got {}", noise_blur_sigma_px));
  if (max_frames < 0) out.push_back(fmt::format("max frames must be ≥ 0, got {}", max_frames));
  for (const std::string& p : body.problems()) out.push_back("body: " + p);
  for (const std::string& p : observation.problems()) out.push_back("observation: " + p);
  if (!start_from_truth)
    for (const std::string& p : start.problems()) out.push_back("start: " + p);
  return out;
}

void SyntheticTrackingOptions::validate() const {
  throw_problems("tracking evaluation", problems());
}

TrackingEvaluation evaluate_tracking(const MotionClip& clip, const Camera& camera,
                                     const MotionModel& model,
                                     const BodyTrackerOptions& tracker_options,
                                     const SyntheticTrackingOptions& options,
                                     const TrackingProgress& progress) {
  options.validate();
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
  result.truth_vertices =
      vary_body(body_vertices(slice_frames(clip, 0, frames), *mapping), options.body);
  const BodySize truth_size = varied_body_size(tracker_options.body_size, options.body);
  result.estimated_vertices = result.truth_vertices;
  result.estimated_vertices.positions_mm.setConstant(std::numeric_limits<double>::quiet_NaN());

  BodyTracker tracker(camera, model, tracker_options);
  const BodyRenderer renderer(camera);
  std::mt19937_64 noise_rng(options.noise_seed);
  std::vector<TruncatedCone> cones;
  const ShadingOptions shading;
  const SilhouetteNoise noise{options.noise_flip_probability, options.noise_blur_sigma_px};
  const auto observe = [&](Eigen::Index f) {
    const RenderedBody rendered =
        render_synthetic_frame(renderer, body_vertex_matrix(result.truth_vertices, f), truth_size,
                               shading, noise, noise_rng, cv::Mat(), cones);
    return make_observation(options.edges_from_shaded_frame ? rendered.colour : cv::Mat(),
                            rendered.mask, options.observation);
  };
  // The state nearest the truth at frame f: the unvaried pose's projection, refined in vertex
  // space onto the varied body (for the tracker's own body the refinement only polishes it).
  const auto nearest_state = [&](Eigen::Index f) {
    const BodyState projected = tracker.state_from_pose(clip.positions_mm.row(f).transpose());
    if (options.body.is_identity()) return projected;
    return tracker.fit_state(body_vertex_matrix(result.truth_vertices, f), projected);
  };
  // The first frames are rendered once: the automatic start looks at them, then they are
  // tracked (the noise generator runs through the frames in order either way).
  std::vector<TrackingObservation> first;
  if (options.start_from_truth) {
    result.start = nearest_state(0);
  } else {
    const Eigen::Index window = std::min<Eigen::Index>(
        frames, static_cast<Eigen::Index>(std::ceil(options.start.window_s * clip.fps - 1e-9)) + 1);
    for (Eigen::Index f = 0; f < window; ++f) first.push_back(observe(f));
    const AutomaticStart found = automatic_start(tracker, first, clip.fps, options.start);
    result.start = found.state;
    result.heading_from_motion = found.heading_from_motion;
  }
  tracker.initialise(result.start);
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
    const TrackingObservation observation = f < static_cast<Eigen::Index>(first.size())
                                                ? std::move(first[static_cast<std::size_t>(f)])
                                                : observe(f);
    const auto start = std::chrono::steady_clock::now();
    const TrackedFrame tracked = tracker.track(observation);
    result.seconds_tracking +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.evaluations += tracked.report.evaluations;
    store(result.estimated_vertices, f, tracked.vertices_mm);
    const BodyState floor_state = nearest_state(f);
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
