#include "duet/render/sample_points.hpp"

#include <cmath>
#include <numbers>

namespace duet {

namespace {

void rebuild_patterns(int edge_count, int interior_count, SampleWorkspace& ws) {
  if (ws.pattern_edge_count != edge_count) {
    ws.edge_ring.resize(static_cast<std::size_t>(edge_count));
    for (int j = 0; j < edge_count; ++j) {
      const double angle = 2.0 * std::numbers::pi * j / edge_count;
      ws.edge_ring[j] =
          cv::Point2f(static_cast<float>(std::cos(angle)), static_cast<float>(std::sin(angle)));
    }
    ws.pattern_edge_count = edge_count;
  }
  if (ws.pattern_interior_count != interior_count) {
    ws.interior_ts.resize(static_cast<std::size_t>(interior_count));
    ws.interior_disc.resize(static_cast<std::size_t>(interior_count));
    const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
    const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int j = 0; j < interior_count; ++j) {
      const double t = (j + 0.5) / interior_count;
      const double s = std::fmod(0.5 + j * golden, 1.0);
      ws.interior_ts[j] = cv::Point2f(static_cast<float>(t), static_cast<float>(s));
      const double radius = std::sqrt(t);
      const double angle = j * golden_angle;
      ws.interior_disc[j] = cv::Point2f(static_cast<float>(radius * std::cos(angle)),
                                        static_cast<float>(radius * std::sin(angle)));
    }
    ws.pattern_interior_count = interior_count;
  }
}

cv::Point2f to_point(const Eigen::Vector2d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y())};
}

}  // namespace

void sample_points(const Camera& camera, std::span<const TruncatedCone> cones, int edge_count,
                   int interior_count, SampleWorkspace& ws) {
  if (edge_count < 0) edge_count = 0;
  if (interior_count < 0) interior_count = 0;
  rebuild_patterns(edge_count, interior_count, ws);
  ws.edge.clear();
  ws.interior.clear();
  ws.projected.resize(cones.size());
  const int plus_count = (edge_count + 1) / 2;
  const int minus_count = edge_count - plus_count;
  for (std::size_t i = 0; i < cones.size(); ++i) {
    const ProjectedCone& p = ws.projected[i] = project_cone(camera, cones[i]);
    if (!p.visible) continue;
    if (p.contained) {
      // An end-on cone: its outline is one ellipse; x along the axis is scaled by the aspect.
      const cv::Point2f centre = to_point(p.centre_px[p.outer_end]);
      const float radius = static_cast<float>(p.radius_px[p.outer_end]);
      const cv::Point2f along = to_point(p.axis_dir * p.aspect) * radius;
      const cv::Point2f across = to_point(p.across) * radius;
      for (const auto& q : ws.edge_ring) ws.edge.push_back(centre + q.x * along + q.y * across);
      for (const auto& q : ws.interior_disc)
        ws.interior.push_back(centre + q.x * along + q.y * across);
      continue;
    }
    const cv::Point2f plus0 = to_point(p.side_plus[0]);
    const cv::Point2f plus_step = to_point(p.side_plus[1]) - plus0;
    const cv::Point2f minus0 = to_point(p.side_minus[0]);
    const cv::Point2f minus_step = to_point(p.side_minus[1]) - minus0;
    for (int j = 0; j < plus_count; ++j)
      ws.edge.push_back(plus0 + ((j + 0.5f) / static_cast<float>(plus_count)) * plus_step);
    for (int j = 0; j < minus_count; ++j)
      ws.edge.push_back(minus0 + ((j + 0.5f) / static_cast<float>(minus_count)) * minus_step);
    for (const auto& ts : ws.interior_ts) {
      const cv::Point2f on_plus = plus0 + ts.x * plus_step;
      const cv::Point2f on_minus = minus0 + ts.x * minus_step;
      ws.interior.push_back(on_plus + ts.y * (on_minus - on_plus));
    }
  }
}

}  // namespace duet
