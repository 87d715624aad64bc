#include "duet/render/body_cones.hpp"

#include <fmt/format.h>

#include <limits>
#include <string>

#include "duet/io/error.hpp"

namespace duet {

void body_cones(const BodyVertexMatrix& vertices_mm, const BodySize& size,
                std::vector<TruncatedCone>& cones) {
  cones.clear();
  const auto& segments = body_segments();
  for (int s = 0; s < kBodySegmentCount; ++s) {
    const auto from = static_cast<int>(segments[s].from);
    const auto to = static_cast<int>(segments[s].to);
    if (!vertices_mm.col(from).allFinite() || !vertices_mm.col(to).allFinite()) continue;
    TruncatedCone cone;
    cone.a_mm = vertices_mm.col(from);
    cone.b_mm = vertices_mm.col(to);
    cone.radius_a_mm = size.radii_mm[s].first;
    cone.radius_b_mm = size.radii_mm[s].second;
    cone.segment = s;
    cones.push_back(cone);
  }
}

std::vector<TruncatedCone> body_cones(const BodyVertexMatrix& vertices_mm, const BodySize& size) {
  std::vector<TruncatedCone> cones;
  cones.reserve(kBodySegmentCount);
  body_cones(vertices_mm, size, cones);
  return cones;
}

BodyVertexMatrix body_vertex_matrix(const MotionClip& vertex_clip, Eigen::Index frame) {
  if (frame < 0 || frame >= vertex_clip.frames())
    throw InvalidArgument(fmt::format("body_vertex_matrix: frame {} outside the clip's {} frames",
                                      frame, vertex_clip.frames()));
  BodyVertexMatrix vertices;
  vertices.setConstant(std::numeric_limits<double>::quiet_NaN());
  const auto& names = body_vertex_names();
  int found = 0;
  for (int v = 0; v < kBodyVertexCount; ++v) {
    const Eigen::Index p = vertex_clip.index_of(std::string(names[v]));
    if (p < 0) continue;
    vertices.col(v) = vertex_clip.point(frame, p);
    ++found;
  }
  if (found == 0)
    throw InvalidArgument(
        "body_vertex_matrix: the clip holds none of the body vertices (head_top, neck, …); map "
        "it with body_vertices() first");
  return vertices;
}

}  // namespace duet
