#include "duet/render/body_renderer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "duet/io/error.hpp"

namespace duet {

namespace {

constexpr float kEmptyDepth = std::numeric_limits<float>::infinity();

// Points per end arc so that the polygon's chords stray at most about 0.25 px from the ellipse:
// the sagitta of n points over a half turn is R·π²/(8(n−1)²).
int arc_points_for(const ProjectedCone& p) {
  const double radius = std::max(p.radius_px[0], p.radius_px[1]);
  return std::clamp(2 + static_cast<int>(std::ceil(std::numbers::pi * std::sqrt(radius / 2.0))), 4,
                    64);
}

// cv::fillConvexPoly colours every pixel its edges pass through: a dilation of about half a
// pixel. Moving each vertex half a pixel inwards (along the bisector of its edges' inward
// normals) makes the fill approximate "pixel centre inside the outline", as the ray cast does.
void shrink_convex_polygon(const std::vector<cv::Point2f>& polygon, float distance,
                           std::vector<cv::Point2f>& shrunk) {
  const std::size_t n = polygon.size();
  shrunk.assign(polygon.begin(), polygon.end());
  if (n < 3) return;
  cv::Point2f centroid(0, 0);
  for (const auto& p : polygon) centroid += p;
  centroid *= 1.0f / static_cast<float>(n);
  const auto inward_normal = [&](const cv::Point2f& from, const cv::Point2f& to,
                                 cv::Point2f& normal) {
    const cv::Point2f edge = to - from;
    const float length = std::hypot(edge.x, edge.y);
    if (length < 1e-4f) return false;
    normal = cv::Point2f(-edge.y, edge.x) * (1.0f / length);
    if (normal.dot(centroid - 0.5f * (from + to)) < 0) normal = -normal;
    return true;
  };
  for (std::size_t i = 0; i < n; ++i) {
    // The nearest distinct neighbours: arcs of a flat end repeat points.
    cv::Point2f before, after;
    bool has_before = false, has_after = false;
    for (std::size_t step = 1; step < n && !has_before; ++step)
      has_before = inward_normal(polygon[(i + n - step) % n], polygon[i], before);
    for (std::size_t step = 1; step < n && !has_after; ++step)
      has_after = inward_normal(polygon[i], polygon[(i + step) % n], after);
    if (!has_before || !has_after) continue;
    cv::Point2f bisector = before + after;
    const float length = std::hypot(bisector.x, bisector.y);
    if (length < 1e-4f) continue;
    bisector *= 1.0f / length;
    shrunk[i] = polygon[i] + bisector * (distance / std::max(0.2f, bisector.dot(before)));
  }
}

// The nearest positive ray parameter at which the ray λ·d (camera frame, d.z = 1, so λ is the
// camera depth) meets a solid truncated cone, and the outward normal there (camera frame).
struct ConeInCamera {
  Eigen::Vector3d w;  // camera centre − end a
  Eigen::Vector3d n;  // unit axis a → b
  double length = 0.0;
  double radius_a = 0.0;
  double radius_b = 0.0;
  double slope = 0.0;  // dr/dh
  double ww = 0.0;
  double wn = 0.0;
};

ConeInCamera cone_in_camera(const Camera& camera, const TruncatedCone& cone) {
  ConeInCamera c;
  const Eigen::Vector3d a = camera.to_camera(cone.a_mm);
  const Eigen::Vector3d b = camera.to_camera(cone.b_mm);
  c.length = (b - a).norm();
  c.n = c.length > 0.0 ? Eigen::Vector3d((b - a) / c.length) : Eigen::Vector3d::UnitZ();
  c.w = -a;
  c.radius_a = cone.radius_a_mm;
  c.radius_b = cone.radius_b_mm;
  c.slope = c.length > 0.0 ? (c.radius_b - c.radius_a) / c.length : 0.0;
  c.ww = c.w.squaredNorm();
  c.wn = c.w.dot(c.n);
  return c;
}

// Returns +inf when the ray misses.
double intersect(const ConeInCamera& c, const Eigen::Vector3d& d, Eigen::Vector3d* normal) {
  double best = std::numeric_limits<double>::infinity();
  int best_kind = -1;  // 0 lateral, 1 cap a, 2 cap b
  const double dn = d.dot(c.n);
  const double wd = c.w.dot(d);
  const double q = 1.0 + c.slope * c.slope;
  // |ρ|² = r(h)² with ρ the radial part of w + λd, h = (w + λd)·n, r(h) = r_a + slope·h.
  const double qa = d.squaredNorm() - dn * dn * q;
  const double qb = 2.0 * (wd - c.wn * dn * q - c.radius_a * c.slope * dn);
  const double qc =
      c.ww - c.wn * c.wn * q - 2.0 * c.radius_a * c.slope * c.wn - c.radius_a * c.radius_a;
  const auto try_lateral = [&](double lambda) {
    if (!(lambda > 0.0) || lambda >= best) return;
    const double h = c.wn + lambda * dn;
    if (h < 0.0 || h > c.length) return;
    best = lambda;
    best_kind = 0;
  };
  if (std::abs(qa) > 1e-12) {
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc >= 0.0) {
      const double root = std::sqrt(disc);
      try_lateral((-qb - root) / (2.0 * qa));
      try_lateral((-qb + root) / (2.0 * qa));
    }
  } else if (std::abs(qb) > 1e-12) {
    try_lateral(-qc / qb);
  }
  if (std::abs(dn) > 1e-12) {
    const auto try_cap = [&](double h, double radius, int kind) {
      const double lambda = (h - c.wn) / dn;
      if (!(lambda > 0.0) || lambda >= best) return;
      const Eigen::Vector3d p = c.w + lambda * d;
      if (p.squaredNorm() - h * h > radius * radius) return;
      best = lambda;
      best_kind = kind;
    };
    try_cap(0.0, c.radius_a, 1);
    try_cap(c.length, c.radius_b, 2);
  }
  if (normal != nullptr && best_kind >= 0) {
    if (best_kind == 1) {
      *normal = -c.n;
    } else if (best_kind == 2) {
      *normal = c.n;
    } else {
      const Eigen::Vector3d p = c.w + best * d;
      const Eigen::Vector3d radial = p - p.dot(c.n) * c.n;
      const double radial_norm = radial.norm();
      // On the axis (a cone of zero radius there) any radial direction will do.
      const Eigen::Vector3d unit_radial = radial_norm > 0.0 ? Eigen::Vector3d(radial / radial_norm)
                                                            : Eigen::Vector3d(-d.normalized());
      // Gradient of |ρ|² − r(h)²: ρ − r·slope·n, i.e. along ρ̂ − slope·n.
      *normal = (unit_radial - c.slope * c.n).normalized();
    }
  }
  return best;
}

}  // namespace

BodyRenderer::BodyRenderer(const Camera& camera) : camera_(camera) {
  validate(camera_, "renderer camera");
  rays_.create(camera_.height, camera_.width, CV_32FC2);
  if (camera_.dist.isZero(0.0)) {
    const double fx = camera_.K(0, 0), fy = camera_.K(1, 1), skew = camera_.K(0, 1);
    const double cx = camera_.K(0, 2), cy = camera_.K(1, 2);
    for (int v = 0; v < camera_.height; ++v) {
      auto* row = rays_.ptr<cv::Vec2f>(v);
      const double y = (v - cy) / fy;
      for (int u = 0; u < camera_.width; ++u)
        row[u] = cv::Vec2f(static_cast<float>((u - cx - skew * y) / fx), static_cast<float>(y));
    }
  } else {
    cv::Mat pixels(camera_.height * camera_.width, 1, CV_32FC2);
    for (int v = 0; v < camera_.height; ++v)
      for (int u = 0; u < camera_.width; ++u)
        pixels.at<cv::Vec2f>(v * camera_.width + u) =
            cv::Vec2f(static_cast<float>(u), static_cast<float>(v));
    cv::Mat k, dist;
    // Eigen stores K column-major; OpenCV reads row-major, so the wrap is Kᵀ.
    k = cv::Mat(cv::Mat(3, 3, CV_64F, const_cast<double*>(camera_.K.data())).t());
    cv::Mat(5, 1, CV_64F, const_cast<double*>(camera_.dist.data())).copyTo(dist);
    cv::Mat normalised;
    // More iterations than OpenCV's default 5 so that strong barrel distortion converges too.
    cv::undistortPoints(
        pixels, normalised, k, dist, cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-9));
    normalised.reshape(2, camera_.height).copyTo(rays_);
  }
}

void BodyRenderer::silhouette(std::span<const TruncatedCone> cones, cv::Mat& mask) const {
  mask.create(camera_.height, camera_.width, CV_8U);
  mask.setTo(0);
  std::vector<cv::Point2f> outline, shrunk;
  std::vector<cv::Point> fixed_point;
  constexpr int kShift = 4;  // sub-pixel vertices: 1/16 px
  for (const auto& cone : cones) {
    const ProjectedCone p = project_cone(camera_, cone);
    if (!p.visible) continue;
    outline.clear();
    append_outline(p, arc_points_for(p), outline);
    shrink_convex_polygon(outline, 0.5f, shrunk);
    fixed_point.clear();
    for (const auto& q : shrunk)
      fixed_point.emplace_back(cvRound(q.x * (1 << kShift)), cvRound(q.y * (1 << kShift)));
    cv::fillConvexPoly(mask, fixed_point, cv::Scalar(255), cv::LINE_8, kShift);
  }
}

cv::Mat BodyRenderer::silhouette(std::span<const TruncatedCone> cones) const {
  cv::Mat mask;
  silhouette(cones, mask);
  return mask;
}

void BodyRenderer::cast_into(std::span<const TruncatedCone> cones, RenderedBody& out,
                             cv::Mat* normals) const {
  const int width = camera_.width, height = camera_.height;
  out.mask = cv::Mat::zeros(height, width, CV_8U);
  out.depth = cv::Mat(height, width, CV_32F, cv::Scalar(kEmptyDepth));
  out.label = cv::Mat(height, width, CV_16S, cv::Scalar(-1));
  if (normals != nullptr) *normals = cv::Mat::zeros(height, width, CV_32FC3);
  const Eigen::Matrix3d world_from_camera = camera_.R.transpose();
  std::vector<cv::Point2f> outline;
  for (std::size_t i = 0; i < cones.size(); ++i) {
    const ProjectedCone p = project_cone(camera_, cones[i]);
    if (!p.visible) continue;
    outline.clear();
    append_outline(p, arc_points_for(p), outline);
    // The ray cast is exact; the approximate outline only bounds the pixels tried, so it is
    // widened by 10 % and 3 px to cover what the approximation neglects.
    const cv::Rect box = cv::boundingRect(outline);
    const int margin = 3 + static_cast<int>(0.1 * std::max(box.width, box.height));
    const cv::Rect tried =
        cv::Rect(box.x - margin, box.y - margin, box.width + 2 * margin, box.height + 2 * margin) &
        cv::Rect(0, 0, width, height);
    const ConeInCamera cone = cone_in_camera(camera_, cones[i]);
    Eigen::Vector3d normal;
    for (int v = tried.y; v < tried.y + tried.height; ++v) {
      const auto* ray = rays_.ptr<cv::Vec2f>(v);
      auto* depth = out.depth.ptr<float>(v);
      for (int u = tried.x; u < tried.x + tried.width; ++u) {
        const Eigen::Vector3d d(ray[u][0], ray[u][1], 1.0);
        const double lambda = intersect(cone, d, normals != nullptr ? &normal : nullptr);
        if (!(lambda < depth[u])) continue;
        depth[u] = static_cast<float>(lambda);
        out.mask.at<unsigned char>(v, u) = 255;
        out.label.at<short>(v, u) = static_cast<short>(i);
        if (normals != nullptr) {
          const Eigen::Vector3d world = world_from_camera * normal;
          normals->at<cv::Vec3f>(v, u) =
              cv::Vec3f(static_cast<float>(world.x()), static_cast<float>(world.y()),
                        static_cast<float>(world.z()));
        }
      }
    }
  }
}

RenderedBody BodyRenderer::cast(std::span<const TruncatedCone> cones) const {
  RenderedBody out;
  cast_into(cones, out, nullptr);
  return out;
}

RenderedBody BodyRenderer::shade(std::span<const TruncatedCone> cones,
                                 const ShadingOptions& options, const cv::Mat& background) const {
  if (!background.empty() && (background.rows != camera_.height ||
                              background.cols != camera_.width || background.type() != CV_8UC3)) {
    if (background.rows != camera_.height)
      throw DimensionError("shade: background rows", camera_.height, background.rows);
    if (background.cols != camera_.width)
      throw DimensionError("shade: background columns", camera_.width, background.cols);
    throw InvalidArgument("shade: the background must be an 8-bit 3-channel (BGR) image");
  }
  if (!(options.ambient >= 0.0 && options.ambient <= 1.0))
    throw InvalidArgument(fmt::format("shade: ambient {} is outside [0, 1]", options.ambient));
  const double light_norm = options.light_direction.norm();
  if (!(light_norm > 0.0) || !options.light_direction.allFinite())
    throw InvalidArgument("shade: the light direction must be a finite non-zero vector");
  const Eigen::Vector3d light = options.light_direction / light_norm;

  RenderedBody out;
  cv::Mat normals;
  cast_into(cones, out, &normals);
  if (background.empty()) {
    out.colour =
        cv::Mat(camera_.height, camera_.width, CV_8UC3,
                cv::Scalar(options.background[0], options.background[1], options.background[2]));
  } else {
    background.copyTo(out.colour);
  }
  const bool per_cone = options.cone_colours.size() == cones.size();
  for (int v = 0; v < camera_.height; ++v) {
    const auto* label = out.label.ptr<short>(v);
    const auto* normal = normals.ptr<cv::Vec3f>(v);
    auto* colour = out.colour.ptr<cv::Vec3b>(v);
    for (int u = 0; u < camera_.width; ++u) {
      if (label[u] < 0) continue;
      const double lambert = std::max(
          0.0, normal[u][0] * light.x() + normal[u][1] * light.y() + normal[u][2] * light.z());
      const double intensity = options.ambient + (1.0 - options.ambient) * lambert;
      const cv::Vec3b base = per_cone ? options.cone_colours[label[u]] : options.colour;
      for (int ch = 0; ch < 3; ++ch)
        colour[u][ch] = cv::saturate_cast<unsigned char>(base[ch] * intensity);
    }
  }
  return out;
}

cv::Mat render_silhouette(const Camera& camera, std::span<const TruncatedCone> cones) {
  return BodyRenderer(camera).silhouette(cones);
}

cv::Mat render_depth(const Camera& camera, std::span<const TruncatedCone> cones) {
  return BodyRenderer(camera).cast(cones).depth;
}

RenderedBody render_shaded(const Camera& camera, std::span<const TruncatedCone> cones,
                           const ShadingOptions& options, const cv::Mat& background) {
  return BodyRenderer(camera).shade(cones, options, background);
}

void add_silhouette_noise(cv::Mat& mask, double flip_probability, double blur_sigma_px,
                          std::mt19937_64& rng) {
  if (!(flip_probability >= 0.0 && flip_probability <= 1.0))
    throw InvalidArgument(
        fmt::format("silhouette noise: flip probability {} is outside [0, 1]", flip_probability));
  if (!(blur_sigma_px >= 0.0))
    throw InvalidArgument(
        fmt::format("silhouette noise: blur sigma {} px must be >= 0", blur_sigma_px));
  if (mask.type() != CV_8U) throw InvalidArgument("silhouette noise: the mask must be CV_8U");
  if (flip_probability > 0.0) {
    if (!mask.isContinuous()) mask = mask.clone();
    auto* data = mask.ptr<unsigned char>();
    const long long total = static_cast<long long>(mask.total());
    // Gaps between flipped pixels are geometric: the same law as one Bernoulli draw per
    // pixel, with one draw per flip.
    std::geometric_distribution<long long> gap(flip_probability);
    for (long long i = gap(rng); i < total; i += 1 + gap(rng)) data[i] = data[i] > 127 ? 0 : 255;
  }
  if (blur_sigma_px > 0.0) cv::GaussianBlur(mask, mask, cv::Size(0, 0), blur_sigma_px);
}

}  // namespace duet
