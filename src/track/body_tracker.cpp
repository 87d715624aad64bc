#include "duet/track/body_tracker.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/model/dual_hmm.hpp"
#include "duet/render/sample_points.hpp"
#include "duet/track/automatic_start.hpp"

namespace duet {
namespace {

constexpr int kStateHeader = 5;  // x, z, height, heading, scale; then the PCA coefficients

double wrap_angle(double angle) { return std::remainder(angle, 2.0 * std::numbers::pi); }

Eigen::Matrix3d rotation_about_y(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

// Nearest-pixel look-up of a CV_32F map; outside the image counts as 0 (background, no edge).
inline float lookup(const cv::Mat& map, const cv::Point2f& p) {
  const int x = static_cast<int>(std::lround(p.x));
  const int y = static_cast<int>(std::lround(p.y));
  if (x < 0 || y < 0 || x >= map.cols || y >= map.rows) return 0.0f;
  return map.at<float>(y, x);
}

// Whether a pixel lies in a projected cone's outline: the quadrilateral of its four tangent
// points or one of its end ellipses (their convex hull is the outline; the quad and the two
// ellipses cover it up to the slivers of the arcs between tangent points, which the ellipses
// hold).
bool inside_projected(const ProjectedCone& c, const Eigen::Vector2d& p) {
  if (!c.visible) return false;
  const auto in_ellipse = [&](int end) {
    const Eigen::Vector2d d = p - c.centre_px[end];
    const double r = c.radius_px[end];
    const double across = d.dot(c.across);
    const double along = d.dot(c.axis_dir);
    const double r_along = r * c.aspect;
    if (r <= 0.0) return false;
    if (r_along < 1e-6) return false;
    return (along * along) / (r_along * r_along) + (across * across) / (r * r) <= 1.0;
  };
  if (c.contained) return in_ellipse(c.outer_end);
  // Convex quad a+ → b+ → b− → a−: inside when every edge sees the point on the same side.
  const std::array<Eigen::Vector2d, 4> quad{c.side_plus[0], c.side_plus[1], c.side_minus[1],
                                            c.side_minus[0]};
  int positive = 0;
  int negative = 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d e = quad[(i + 1) % 4] - quad[i];
    const Eigen::Vector2d q = p - quad[i];
    const double cross = e.x() * q.y() - e.y() * q.x();
    positive += cross > 0.0;
    negative += cross < 0.0;
  }
  if (positive == 0 || negative == 0) return true;
  return in_ellipse(0) || in_ellipse(1);
}

Eigen::VectorXd to_vector(const BodyState& s) {
  Eigen::VectorXd x(kStateHeader + s.coefficients.size());
  x << s.x_mm, s.z_mm, s.height_mm, s.heading_rad, s.scale, s.coefficients;
  return x;
}

BodyState to_state(const Particle& p) {
  BodyState s;
  s.x_mm = p.x[0];
  s.z_mm = p.x[1];
  s.height_mm = p.x[2];
  s.heading_rad = p.x[3];
  s.scale = p.x[4];
  s.coefficients = p.x.tail(p.x.size() - kStateHeader);
  s.hmm_state = p.label;
  return s;
}

// 20 × P weights of the vertex mapping over the model's points.
Eigen::MatrixXd vertex_weight_matrix(const VertexMapping& mapping,
                                     const std::vector<std::string>& points) {
  Eigen::MatrixXd w =
      Eigen::MatrixXd::Zero(kBodyVertexCount, static_cast<Eigen::Index>(points.size()));
  for (int v = 0; v < kBodyVertexCount; ++v) {
    for (const auto& [name, weight] : mapping.sources[static_cast<std::size_t>(v)]) {
      const auto it = std::find(points.begin(), points.end(), name);
      if (it == points.end()) {
        throw InvalidArgument(
            fmt::format("vertex mapping '{}' needs point '{}', which the motion "
                        "model lacks",
                        mapping.name, name));
      }
      w(v, it - points.begin()) += weight;
    }
  }
  return w;
}

}  // namespace

std::vector<std::string> BodyTrackerOptions::problems() const {
  std::vector<std::string> problems = annealing.problems();
  if (edge_samples_per_segment < 0 || interior_samples_per_segment < 0 ||
      edge_samples_per_segment + interior_samples_per_segment == 0) {
    problems.push_back("sample counts must be ≥ 0 and not both 0");
  }
  for (const auto& [name, value] :
       {std::pair{"edge weight", edge_weight}, std::pair{"region weight", region_weight},
        std::pair{"prior weight", prior_weight}, std::pair{"coverage weight", coverage_weight},
        std::pair{"ground sigma", sigma_ground_mm}, std::pair{"height sigma", sigma_height_mm},
        std::pair{"heading sigma", sigma_heading_rad}, std::pair{"scale sigma", sigma_scale},
        std::pair{"coefficient sigma", sigma_coefficients},
        std::pair{"ground weight", ground_weight}, std::pair{"foot weight", foot_weight},
        std::pair{"ground velocity gain", ground_velocity_gain},
        std::pair{"ground velocity delay", ground_velocity_delay_s},
        std::pair{"maximum ground speed", max_ground_speed_mm_s}}) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      problems.push_back(fmt::format("{} must be finite and ≥ 0, got {}", name, value));
    }
  }
  if (!(min_scale > 0.0 && min_scale <= 1.0 && max_scale >= 1.0 && std::isfinite(max_scale))) {
    problems.push_back(fmt::format("scale bounds must satisfy 0 < min ≤ 1 ≤ max, got [{}, {}]",
                                   min_scale, max_scale));
  }
  if (!(foot_scale_mm > 0.0) || !std::isfinite(foot_scale_mm)) {
    problems.push_back(fmt::format("foot scale must be finite and > 0 mm, got {}", foot_scale_mm));
  }
  if (!(foot_cap_mm >= foot_scale_mm) || !std::isfinite(foot_cap_mm)) {
    problems.push_back(fmt::format("foot cap must be finite and ≥ the foot scale ({} mm), got {}",
                                   foot_scale_mm, foot_cap_mm));
  }
  if (!(prior_pull >= 0.0 && prior_pull <= 1.0)) {
    problems.push_back(fmt::format("prior pull must be in [0, 1], got {}", prior_pull));
  }
  return problems;
}

void BodyTrackerOptions::validate() const { throw_problems("body tracker", problems()); }

std::vector<std::string> ObservationOptions::problems() const {
  std::vector<std::string> out;
  if (!(edge_blur_sigma_px >= 0.0 && silhouette_blur_sigma_px >= 0.0 &&
        std::isfinite(edge_blur_sigma_px) && std::isfinite(silhouette_blur_sigma_px)))
    out.push_back(fmt::format("blur sigmas must be finite and ≥ 0, got {} and {} px",
                              edge_blur_sigma_px, silhouette_blur_sigma_px));
  if (coverage_samples < 0)
    out.push_back(fmt::format("coverage samples must be ≥ 0, got {}", coverage_samples));
  return out;
}

TrackingObservation make_observation(const cv::Mat& frame, const cv::Mat& silhouette_mask,
                                     const ObservationOptions& options) {
  if (silhouette_mask.empty() || silhouette_mask.type() != CV_8U) {
    throw InvalidArgument("tracking observation: the silhouette must be a non-empty 8-bit mask");
  }
  TrackingObservation out;
  cv::Mat mask_float;
  silhouette_mask.convertTo(mask_float, CV_32F, 1.0 / 255.0);
  cv::threshold(mask_float, mask_float, 1.0, 1.0, cv::THRESH_TRUNC);
  if (options.silhouette_blur_sigma_px > 0.0) {
    cv::GaussianBlur(mask_float, out.silhouette, cv::Size(), options.silhouette_blur_sigma_px);
  } else {
    out.silhouette = mask_float;
  }

  // A 5 × 5 median first: isolated flipped pixels (salt noise) are not the person; a coverage
  // term that asked the body to reach them would pull it apart, and one under the feet would
  // move the foot pixel down.
  cv::Mat cleaned;
  if (options.coverage_samples > 0 || options.locate_foot) {
    cv::medianBlur(silhouette_mask, cleaned, 5);
  }
  if (options.locate_foot) {
    // The median also wears about half a pixel off a small convex foot's lowest rows, which
    // the foot term would read as the person standing farther away (a bias of 40 mm at 5 m on
    // 320 × 240). The mask's own pixels within one pixel of the cleaned person restore the
    // outline there while flips farther out stay removed.
    cv::Mat grown;
    cv::dilate(cleaned, grown, cv::Mat());
    const cv::Mat restored = grown & silhouette_mask;
    const std::optional<SilhouetteFoot> foot = silhouette_foot_pixel(restored);
    if (foot && foot_pixel_is_reliable(*foot, restored.size(), options.region))
      out.foot_px = foot->foot_px;
  }
  if (options.coverage_samples > 0) {
    // Even stride over the foreground in row-major order: deterministic, and the points spread
    // over the whole person in proportion to its area.
    std::vector<cv::Point> foreground;
    cv::findNonZero(cleaned, foreground);
    const std::size_t wanted = static_cast<std::size_t>(options.coverage_samples);
    const std::size_t count = std::min(wanted, foreground.size());
    out.foreground_points.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
      const cv::Point& p = foreground[(2 * i + 1) * foreground.size() / (2 * count)];
      out.foreground_points.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    }
  }

  cv::Mat grey;
  if (frame.empty()) {
    grey = mask_float;
  } else {
    if (frame.size() != silhouette_mask.size()) {
      throw DimensionError("tracking observation: frame width", silhouette_mask.cols, frame.cols);
    }
    cv::Mat g8;
    if (frame.channels() == 3) {
      cv::cvtColor(frame, g8, cv::COLOR_BGR2GRAY);
    } else {
      g8 = frame;
    }
    g8.convertTo(grey, CV_32F, 1.0 / 255.0);
  }
  cv::Mat gx, gy, magnitude;
  cv::Sobel(grey, gx, CV_32F, 1, 0, 3);
  cv::Sobel(grey, gy, CV_32F, 0, 1, 3);
  cv::magnitude(gx, gy, magnitude);
  // Scale by a high percentile rather than the maximum so one sharp corner does not dim the rest.
  cv::Mat flat = magnitude.reshape(1, 1).clone();
  const int k = std::max(0, static_cast<int>(0.99 * (flat.cols - 1)));
  std::nth_element(flat.ptr<float>(), flat.ptr<float>() + k, flat.ptr<float>() + flat.cols);
  const float scale = flat.at<float>(0, k);
  if (scale > 0.0f) magnitude *= 1.0f / scale;
  cv::threshold(magnitude, magnitude, 1.0, 1.0, cv::THRESH_TRUNC);
  if (options.edge_blur_sigma_px > 0.0) {
    cv::GaussianBlur(magnitude, out.edges, cv::Size(), options.edge_blur_sigma_px);
  } else {
    out.edges = magnitude;
  }
  return out;
}

// The particle model: the body state's energy on the current observation and the HMM prior.
class BodyTracker::Model final : public ParticleModel {
 public:
  explicit Model(const BodyTracker& tracker) : tracker_(tracker) {
    const auto& hmm = tracker.model_.hmm;
    cumulative_transition_ = hmm.transition();
    for (Eigen::Index i = 0; i < cumulative_transition_.rows(); ++i) {
      for (Eigen::Index j = 1; j < cumulative_transition_.cols(); ++j) {
        cumulative_transition_(i, j) += cumulative_transition_(i, j - 1);
      }
    }
  }

  void set_observation(const TrackingObservation* observation) { observation_ = observation; }
  void set_drift(const Eigen::Vector2d& drift_mm) { drift_mm_ = drift_mm; }

  double energy(const Particle& particle) const override {
    return tracker_.energy_of(to_state(particle), *observation_,
                              tracker_.frame_foot_ ? &*tracker_.frame_foot_ : nullptr);
  }

  void predict(Particle& particle, std::mt19937_64& rng) const override {
    const BodyTrackerOptions& o = tracker_.options_;
    particle.x[0] += drift_mm_.x();
    particle.x[1] += drift_mm_.y();
    if (!o.use_hmm_prior) return;
    const auto& emission = tracker_.model_.hmm.emission();
    if (particle.label < 0) {
      particle.label = most_likely_state(particle.x.tail(particle.x.size() - kStateHeader));
    }
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const double u = uniform(rng);
    const auto row = cumulative_transition_.row(particle.label);
    Eigen::Index next = 0;
    while (next + 1 < row.size() && row[next] < u) ++next;
    particle.label = static_cast<int>(next);
    auto coefficients = particle.x.tail(particle.x.size() - kStateHeader);
    coefficients += o.prior_pull * (emission.state(next).mean() - coefficients);
  }

  void diffuse(Particle& particle, const Eigen::VectorXd& sigma,
               std::mt19937_64& rng) const override {
    ParticleModel::diffuse(particle, sigma, rng);
    particle.x[3] = wrap_angle(particle.x[3]);
    particle.x[4] =
        std::clamp(particle.x[4], tracker_.options_.min_scale, tracker_.options_.max_scale);
  }

  Particle estimate(const std::vector<Particle>& particles,
                    const Eigen::VectorXd& weights) const override {
    Particle mean = ParticleModel::estimate(particles, weights);
    // Heading is circular: average unit vectors, not angles.
    double s = 0.0;
    double c = 0.0;
    for (std::size_t i = 0; i < particles.size(); ++i) {
      s += weights[static_cast<Eigen::Index>(i)] * std::sin(particles[i].x[3]);
      c += weights[static_cast<Eigen::Index>(i)] * std::cos(particles[i].x[3]);
    }
    mean.x[3] = std::atan2(s, c);
    return mean;
  }

  int most_likely_state(const Eigen::Ref<const Eigen::VectorXd>& coefficients) const {
    const auto& emission = tracker_.model_.hmm.emission();
    int best = 0;
    double best_log = -std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < emission.states(); ++j) {
      const double l = emission.state(j).log_density(coefficients) +
                       std::log(std::max(tracker_.model_.hmm.initial()[j], 1e-300));
      if (l > best_log) {
        best_log = l;
        best = static_cast<int>(j);
      }
    }
    return best;
  }

 private:
  const BodyTracker& tracker_;
  const TrackingObservation* observation_ = nullptr;
  Eigen::Vector2d drift_mm_ = Eigen::Vector2d::Zero();  // this frame's predicted ground step
  Eigen::MatrixXd cumulative_transition_;
};

BodyTracker::BodyTracker(const Camera& camera, MotionModel model, BodyTrackerOptions options)
    : camera_(camera),
      model_(std::move(model)),
      options_(std::move(options)),
      filter_((options_.validate(), options_.annealing)) {
  validate(camera_, "tracking camera");
  if (model_.frame != CoordinateFrame::Body) {
    throw InvalidArgument(
        "the tracker needs a motion model trained in the body frame (duet train hmm --frame "
        "body); this one is in room coordinates");
  }
  const auto mapping = find_vertex_mapping(model_.points);
  if (!mapping) {
    throw InvalidArgument(
        "the motion model's points match no body-vertex mapping (CMU BVH, "
        "CMU ASF, hhi or the vertex names)");
  }
  vertex_weights_ = vertex_weight_matrix(*mapping, model_.points);
  // Fold the vertex mapping into the eigenspace: flat vertices = vertex_mean_ + vertex_basis_·y.
  const Eigen::Index points = static_cast<Eigen::Index>(model_.points.size());
  const auto fold = [&](const Eigen::Ref<const Eigen::VectorXd>& pose) {
    const Eigen::Map<const Eigen::Matrix3Xd> p(pose.data(), 3, points);
    const Eigen::Matrix3Xd v = p * vertex_weights_.transpose();
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(v.data(), v.size()));
  };
  vertex_mean_ = fold(model_.eigenspace.mean());
  vertex_basis_.resize(3 * kBodyVertexCount, model_.eigenspace.dims());
  for (Eigen::Index j = 0; j < model_.eigenspace.dims(); ++j) {
    vertex_basis_.col(j) = fold(model_.eigenspace.basis().col(j));
  }
  for (int v = 0; v < kBodyVertexCount; ++v) {
    vertex_present_[static_cast<std::size_t>(v)] = vertex_weights_.row(v).cwiseAbs().sum() != 0.0;
  }
  particle_model_ = std::make_unique<Model>(*this);
  Eigen::Matrix3d pixel_from_floor;
  pixel_from_floor << camera_.R.col(0), camera_.R.col(2), camera_.t;
  pixel_from_floor = camera_.K * pixel_from_floor;
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(pixel_from_floor);
  if (lu.isInvertible()) floor_from_pixel_ = lu.inverse();
}

BodyTracker::~BodyTracker() = default;

Eigen::VectorXd BodyTracker::world_pose(const BodyState& state) const {
  if (state.coefficients.size() != model_.eigenspace.dims()) {
    throw DimensionError("body state coefficients", model_.eigenspace.dims(),
                         state.coefficients.size());
  }
  Eigen::VectorXd pose = model_.eigenspace.reconstruct(state.coefficients);
  const Eigen::Matrix3d r = state.scale * rotation_about_y(state.heading_rad);
  const Eigen::Vector3d t(state.x_mm, state.height_mm, state.z_mm);
  Eigen::Map<Eigen::Matrix3Xd> points(pose.data(), 3, pose.size() / 3);
  points = (r * points).colwise() + t;
  return pose;
}

BodyVertexMatrix BodyTracker::world_vertices(const BodyState& state) const {
  if (state.coefficients.size() != model_.eigenspace.dims()) {
    throw DimensionError("body state coefficients", model_.eigenspace.dims(),
                         state.coefficients.size());
  }
  BodyVertexMatrix vertices;
  vertices_into(state, vertices);
  return vertices;
}

void BodyTracker::vertices_into(const BodyState& state, BodyVertexMatrix& vertices) const {
  // The vertices are linear in the coefficients (vertex = W · (μ + U y) per point), so the
  // 60 × k map is folded once in the constructor and a particle costs one small product.
  Eigen::Map<Eigen::Matrix<double, 3 * kBodyVertexCount, 1>> flat(vertices.data());
  flat.noalias() = vertex_mean_;
  flat.noalias() += vertex_basis_ * state.coefficients;
  const Eigen::Matrix3d r = state.scale * rotation_about_y(state.heading_rad);
  const Eigen::Vector3d t(state.x_mm, state.height_mm, state.z_mm);
  vertices = (r * vertices).colwise() + t;
  for (int v = 0; v < kBodyVertexCount; ++v) {
    if (!vertex_present_[static_cast<std::size_t>(v)]) {
      vertices.col(v).setConstant(std::numeric_limits<double>::quiet_NaN());
    }
  }
}

double BodyTracker::energy(const BodyState& state, const TrackingObservation& observation) const {
  const std::optional<FootReference> foot =
      options_.foot_weight > 0.0 ? foot_reference(observation) : std::nullopt;
  return energy_of(state, observation, foot ? &*foot : nullptr);
}

double foot_penalty(double offset_mm, double scale_mm, double cap_mm) {
  const double u = std::min(std::abs(offset_mm), cap_mm) / scale_mm;
  return u <= 1.0 ? u * u : 2.0 * u - 1.0;
}

std::optional<BodyTracker::FootReference> BodyTracker::foot_reference(
    const TrackingObservation& observation) const {
  if (!observation.foot_px || !floor_from_pixel_) return std::nullopt;
  Eigen::Vector3d floor;
  try {
    floor = camera_.pixel_to_plane(*observation.foot_px, 0.0);
  } catch (const NumericalError&) {
    return std::nullopt;  // above the horizon: the pixel fixes no floor point
  }
  FootReference out;
  const Eigen::Vector3d c = camera_.to_camera(floor);
  out.depth_mm = c.z();
  // The foot pixel without lens distortion (K applied to the ray's normalised direction); near
  // the foot the same shift undistorts the body's lowest pixel, which lies a few pixels away.
  const Eigen::Vector3d undistorted = camera_.K * (c / c.z());
  out.undistort_px = undistorted.head<2>() - *observation.foot_px;
  Eigen::Vector3d away = floor - camera_.centre_world();
  away.y() = 0.0;
  if (away.norm() > 0.0) away.normalize();
  // Under a camera looking straight down the floor has no "away"; keep the factor from blowing
  // up there (the depth difference is then read as at most 5 × the floor distance).
  out.depth_per_floor_mm = std::max(camera_.R.row(2).dot(away), 0.2);
  return out;
}

double BodyTracker::foot_offset_of(const std::vector<ProjectedCone>& projected,
                                   const FootReference& foot) const {
  // The lowest point of the outline: each end ellipse c + R (aspect cos θ · axis + sin θ ·
  // across) reaches its largest row at cos θ ∝ aspect · axis.y, sin θ ∝ across.y.
  double best_row = -std::numeric_limits<double>::infinity();
  Eigen::Vector2d lowest = Eigen::Vector2d::Zero();
  for (const ProjectedCone& cone : projected) {
    if (!cone.visible) continue;
    const Eigen::Vector2d a = cone.aspect * cone.axis_dir;
    const double reach = std::hypot(a.y(), cone.across.y());
    for (int end = 0; end < 2; ++end) {
      const double r = cone.radius_px[static_cast<std::size_t>(end)];
      const Eigen::Vector2d& centre = cone.centre_px[static_cast<std::size_t>(end)];
      const double row = centre.y() + r * reach;
      if (!(row > best_row)) continue;
      best_row = row;
      lowest = centre;
      if (reach > 0.0) lowest += r * (a * a.y() + cone.across * cone.across.y()) / reach;
    }
  }
  if (!std::isfinite(best_row)) return options_.foot_cap_mm;
  const Eigen::Vector2d undistorted = lowest + foot.undistort_px;
  const Eigen::Vector3d q = *floor_from_pixel_ * undistorted.homogeneous();
  const Eigen::Vector3d floor(q.x() / q.z(), 0.0, q.y() / q.z());
  const double depth = camera_.to_camera(floor).z();
  // A ray that meets the floor behind the camera (or not at all) is beyond every cap.
  if (!(depth > 0.0) || !std::isfinite(depth)) return options_.foot_cap_mm;
  return (depth - foot.depth_mm) / foot.depth_per_floor_mm;
}

std::optional<double> BodyTracker::foot_offset_mm(const BodyState& state,
                                                  const TrackingObservation& observation) const {
  if (state.coefficients.size() != model_.eigenspace.dims()) {
    throw DimensionError("body state coefficients", model_.eigenspace.dims(),
                         state.coefficients.size());
  }
  const std::optional<FootReference> foot = foot_reference(observation);
  if (!foot) return std::nullopt;
  std::vector<TruncatedCone> cones;
  BodySize size;
  BodyVertexMatrix vertices;
  vertices_into(state, vertices);
  body_cones(vertices, scaled_body_size(state.scale, size), cones);
  std::vector<ProjectedCone> projected;
  for (const TruncatedCone& cone : cones) projected.push_back(project_cone(camera_, cone));
  return foot_offset_of(projected, *foot);
}

double BodyTracker::energy_of(const BodyState& state, const TrackingObservation& observation,
                              const FootReference* foot) const {
  // Per-thread scratch: energy() runs concurrently on the particles of a layer.
  thread_local std::vector<TruncatedCone> cones;
  thread_local SampleWorkspace workspace;
  thread_local BodySize size;
  BodyVertexMatrix vertices;
  vertices_into(state, vertices);
  body_cones(vertices, scaled_body_size(state.scale, size), cones);
  sample_points(camera_, cones, options_.edge_samples_per_segment,
                options_.interior_samples_per_segment, workspace);
  if (workspace.edge.empty() && workspace.interior.empty()) {
    return std::numeric_limits<double>::infinity();
  }
  double edge_term = 0.0;
  for (const auto& p : workspace.edge) {
    const double miss = 1.0 - lookup(observation.edges, p);
    edge_term += miss * miss;
  }
  double region_term = 0.0;
  for (const auto& p : workspace.interior) {
    const double miss = 1.0 - lookup(observation.silhouette, p);
    region_term += miss * miss;
  }
  if (!workspace.edge.empty()) edge_term /= static_cast<double>(workspace.edge.size());
  if (!workspace.interior.empty()) region_term /= static_cast<double>(workspace.interior.size());
  double energy = options_.edge_weight * edge_term + options_.region_weight * region_term;
  if (options_.coverage_weight > 0.0 && !observation.foreground_points.empty()) {
    long missed = 0;
    for (const auto& p : observation.foreground_points) {
      const Eigen::Vector2d q(p.x, p.y);
      bool covered = false;
      for (const auto& c : workspace.projected) {
        if (inside_projected(c, q)) {
          covered = true;
          break;
        }
      }
      missed += !covered;
    }
    energy += options_.coverage_weight * static_cast<double>(missed) /
              static_cast<double>(observation.foreground_points.size());
  }
  if (options_.ground_weight > 0.0) {
    const double lift = (lowest_foot_mm(vertices) - foot_height_mm_) / 100.0;
    if (std::isfinite(lift)) energy += options_.ground_weight * lift * lift;
  }
  if (foot != nullptr && options_.foot_weight > 0.0) {
    energy += options_.foot_weight * foot_penalty(foot_offset_of(workspace.projected, *foot),
                                                  options_.foot_scale_mm, options_.foot_cap_mm);
  }
  if (options_.use_hmm_prior && options_.prior_weight > 0.0 && state.hmm_state >= 0) {
    const Gaussian& g = model_.hmm.emission().state(state.hmm_state);
    energy += options_.prior_weight * 0.5 * g.mahalanobis_squared(state.coefficients);
  }
  return energy;
}

const BodySize& BodyTracker::scaled_body_size(double scale, BodySize& scratch) const {
  if (scale == 1.0) return options_.body_size;
  scratch = options_.body_size;
  scratch.height_mm *= scale;
  for (auto& [from, to] : scratch.radii_mm) {
    from *= scale;
    to *= scale;
  }
  return scratch;
}

double BodyTracker::lowest_foot_mm(const BodyVertexMatrix& vertices) const {
  static const std::array<int, 4> feet = [] {
    std::array<int, 4> out{};
    const auto& names = body_vertex_names();
    const std::array<std::string_view, 4> wanted{"left_ankle", "left_toe", "right_ankle",
                                                 "right_toe"};
    for (std::size_t i = 0; i < wanted.size(); ++i) {
      out[i] = static_cast<int>(std::find(names.begin(), names.end(), wanted[i]) - names.begin());
    }
    return out;
  }();
  double lowest = std::numeric_limits<double>::infinity();
  for (const int v : feet) {
    if (vertex_present_[static_cast<std::size_t>(v)]) lowest = std::min(lowest, vertices(1, v));
  }
  return std::isfinite(lowest) ? lowest : std::numeric_limits<double>::quiet_NaN();
}

void BodyTracker::initialise(const BodyState& start) {
  Particle particle{to_vector(start), start.hmm_state};
  if (particle.label < 0 && options_.use_hmm_prior) {
    particle.label = particle_model_->most_likely_state(start.coefficients);
  }
  Eigen::VectorXd spread = Eigen::VectorXd::Zero(particle.x.size());
  spread.head<kStateHeader>() << options_.sigma_ground_mm, options_.sigma_ground_mm,
      options_.sigma_height_mm, options_.sigma_heading_rad, options_.sigma_scale;
  const Eigen::VectorXd& lambda = model_.eigenspace.eigenvalues();
  for (Eigen::Index i = 0; i < start.coefficients.size(); ++i) {
    spread[kStateHeader + i] = options_.sigma_coefficients * std::sqrt(std::max(lambda[i], 0.0));
  }
  filter_.initialise(particle, spread);
  last_ground_mm_ = Eigen::Vector2d(start.x_mm, start.z_mm);
  ground_step_mm_.setZero();
  frames_since_start_ = 0;
  BodyVertexMatrix vertices;
  vertices_into(start, vertices);
  foot_height_mm_ = lowest_foot_mm(vertices);
}

BodyState BodyTracker::state_from_pose(
    const Eigen::Ref<const Eigen::VectorXd>& world_pose_mm) const {
  if (world_pose_mm.size() != 3 * static_cast<Eigen::Index>(model_.points.size())) {
    throw DimensionError("pose for the tracker's points",
                         3 * static_cast<Eigen::Index>(model_.points.size()), world_pose_mm.size());
  }
  MotionClip one;
  one.point_names = model_.points;
  one.fps = model_.fps;
  one.positions_mm = world_pose_mm.transpose();
  const SceneTransform body_from_world = body_from_room(one, 0, BodyFrameSpec{});
  const SceneTransform world_from_body = body_from_world.inverse();
  BodyState state;
  state.x_mm = world_from_body.translation_mm.x();
  state.height_mm = world_from_body.translation_mm.y();
  state.z_mm = world_from_body.translation_mm.z();
  state.heading_rad = std::atan2(world_from_body.rotation(0, 2), world_from_body.rotation(0, 0));
  state.coefficients = model_.eigenspace.project(transformed_pose(world_pose_mm, body_from_world));
  state.hmm_state = particle_model_->most_likely_state(state.coefficients);
  return state;
}

BodyState BodyTracker::fit_state(const BodyVertexMatrix& target_mm, const BodyState& initial,
                                 int iterations) const {
  if (initial.coefficients.size() != model_.eigenspace.dims()) {
    throw DimensionError("initial state coefficients", model_.eigenspace.dims(),
                         initial.coefficients.size());
  }
  std::vector<int> used;
  for (int v = 0; v < kBodyVertexCount; ++v) {
    if (vertex_present_[static_cast<std::size_t>(v)] && target_mm.col(v).allFinite())
      used.push_back(v);
  }
  if (used.size() < 3) throw NumericalError("fit state: fewer than 3 vertices to fit");
  const Eigen::Index n = static_cast<Eigen::Index>(used.size());
  const Eigen::Index k = model_.eigenspace.dims();
  Eigen::MatrixXd basis(3 * n, k);
  Eigen::VectorXd mean(3 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    basis.middleRows(3 * i, 3) = vertex_basis_.middleRows(3 * used[static_cast<std::size_t>(i)], 3);
    mean.segment<3>(3 * i) = vertex_mean_.segment<3>(3 * used[static_cast<std::size_t>(i)]);
  }
  // Unknowns (s, s·y): the body-frame target ≈ s (mean + basis y) is linear in them.
  Eigen::MatrixXd design(3 * n, k + 1);
  design.col(0) = mean;
  design.rightCols(k) = basis;
  const auto solver = design.colPivHouseholderQr();
  BodyState state = initial;
  Eigen::VectorXd body(3 * n);
  for (int it = 0; it < iterations; ++it) {
    // Coefficients for the current placement: the target in the body frame, then linear.
    const Eigen::Matrix3d r = rotation_about_y(state.heading_rad);
    const Eigen::Vector3d t(state.x_mm, state.height_mm, state.z_mm);
    for (Eigen::Index i = 0; i < n; ++i)
      body.segment<3>(3 * i) =
          r.transpose() * (target_mm.col(used[static_cast<std::size_t>(i)]) - t);
    const Eigen::VectorXd solution = solver.solve(body);
    state.scale = std::clamp(solution[0], options_.min_scale, options_.max_scale);
    state.coefficients = solution.tail(k) / state.scale;
    // Placement for these coefficients: the turn about +Y that best maps the model's (x, z) onto
    // the target's after centring, then the translation between the centroids.
    const Eigen::VectorXd model_flat = state.scale * (mean + basis * state.coefficients);
    Eigen::Vector3d model_centre = Eigen::Vector3d::Zero();
    Eigen::Vector3d target_centre = Eigen::Vector3d::Zero();
    for (Eigen::Index i = 0; i < n; ++i) {
      model_centre += model_flat.segment<3>(3 * i) / static_cast<double>(n);
      target_centre += target_mm.col(used[static_cast<std::size_t>(i)]) / static_cast<double>(n);
    }
    double dot = 0.0;
    double cross = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d q = model_flat.segment<3>(3 * i) - model_centre;
      const Eigen::Vector3d p = target_mm.col(used[static_cast<std::size_t>(i)]) - target_centre;
      dot += p.x() * q.x() + p.z() * q.z();
      cross += p.x() * q.z() - p.z() * q.x();
    }
    state.heading_rad = std::atan2(cross, dot);
    const Eigen::Vector3d shift =
        target_centre - rotation_about_y(state.heading_rad) * model_centre;
    state.x_mm = shift.x();
    state.height_mm = shift.y();
    state.z_mm = shift.z();
  }
  state.hmm_state = particle_model_->most_likely_state(state.coefficients);
  return state;
}

BodyState BodyTracker::state_from_silhouette(const TrackingObservation& observation) const {
  cv::Mat mask;
  cv::threshold(observation.silhouette, mask, 0.5, 255, cv::THRESH_BINARY);
  mask.convertTo(mask, CV_8U);
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids);
  int best = -1;
  int best_area = 0;
  for (int i = 1; i < count; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) > best_area) {
      best_area = stats.at<int>(i, cv::CC_STAT_AREA);
      best = i;
    }
  }
  if (best < 0) throw NumericalError("cannot start tracking: the first silhouette is empty");
  const double left = stats.at<int>(best, cv::CC_STAT_LEFT);
  const double width = stats.at<int>(best, cv::CC_STAT_WIDTH);
  const double bottom =
      stats.at<int>(best, cv::CC_STAT_TOP) + stats.at<int>(best, cv::CC_STAT_HEIGHT);
  const Eigen::Vector3d foot = camera_.pixel_to_plane(Eigen::Vector2d(left + 0.5 * width, bottom));

  // The most probable state's mean pose, turned to each of 8 headings; keep the best fit.
  const Eigen::Index start_state = [&] {
    Eigen::Index s = 0;
    model_.hmm.initial().maxCoeff(&s);
    return s;
  }();
  BodyState best_state;
  double best_energy = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 8; ++k) {
    BodyState s;
    s.x_mm = foot.x();
    s.z_mm = foot.z();
    s.heading_rad = wrap_angle(k * std::numbers::pi / 4.0);
    s.coefficients = model_.hmm.emission().state(start_state).mean();
    s.hmm_state = static_cast<int>(start_state);
    const double e = energy(s, observation);
    if (e < best_energy) {
      best_energy = e;
      best_state = s;
    }
  }
  return best_state;
}

TrackedFrame BodyTracker::track(const TrackingObservation& observation) {
  if (observation.edges.size() != cv::Size(camera_.width, camera_.height) ||
      observation.silhouette.size() != observation.edges.size()) {
    throw DimensionError("tracking observation width", camera_.width, observation.edges.cols);
  }
  particle_model_->set_observation(&observation);
  frame_foot_ = options_.foot_weight > 0.0 ? foot_reference(observation) : std::nullopt;
  Eigen::VectorXd sigma(kStateHeader + model_.eigenspace.dims());
  sigma.head<kStateHeader>() << options_.sigma_ground_mm, options_.sigma_ground_mm,
      options_.sigma_height_mm, options_.sigma_heading_rad, options_.sigma_scale;
  const Eigen::VectorXd& lambda = model_.eigenspace.eigenvalues();
  for (Eigen::Index i = 0; i < model_.eigenspace.dims(); ++i) {
    sigma[kStateHeader + i] = options_.sigma_coefficients * std::sqrt(std::max(lambda[i], 0.0));
  }
  const bool predicting = static_cast<double>(frames_since_start_) >=
                          options_.ground_velocity_delay_s * model_.fps - 1e-9;
  const Eigen::Vector2d drift =
      predicting ? Eigen::Vector2d(options_.ground_velocity_gain * ground_step_mm_)
                 : Eigen::Vector2d::Zero();
  particle_model_->set_drift(drift);
  ++frames_since_start_;
  TrackedFrame frame;
  const Particle estimate = filter_.step(*particle_model_, sigma, &frame.report);
  particle_model_->set_observation(nullptr);
  frame_foot_.reset();
  frame.state = to_state(estimate);
  const Eigen::Vector2d ground(frame.state.x_mm, frame.state.z_mm);
  // The step is averaged from the first predicted frame on: the settling frames' jumps are the
  // start's errors, not the walk.
  if (last_ground_mm_ && predicting) {
    ground_step_mm_ = 0.5 * (ground_step_mm_ + (ground - *last_ground_mm_));
    const double longest = options_.max_ground_speed_mm_s / model_.fps;
    if (ground_step_mm_.norm() > longest) ground_step_mm_ *= longest / ground_step_mm_.norm();
  }
  last_ground_mm_ = ground;
  frame.pose_mm = world_pose(frame.state);
  frame.vertices_mm = world_vertices(frame.state);
  return frame;
}

}  // namespace duet
