// The body model (docs/body.md) as solid geometry: the 16 segments of a pose as truncated cones in
// world millimetres, ready to be projected, rendered and sampled (docs/render.md).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "duet/body/body_model.hpp"
#include "duet/io/motion_clip.hpp"

namespace duet {

/// A solid truncated cone: the convex hull of two discs perpendicular to the axis a→b.
/// Units: mm, world frame. Invariants: radius_a_mm, radius_b_mm >= 0. `segment` is the index
/// into body_segments() (or any caller's id), carried into label images and samples.
struct TruncatedCone {
  Eigen::Vector3d a_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_mm = Eigen::Vector3d::Zero();
  double radius_a_mm = 0.0;
  double radius_b_mm = 0.0;
  int segment = 0;
};

/// The 20 body vertices of one frame, one column each in BodyVertex order; an absent vertex is
/// a NaN column.
using BodyVertexMatrix = Eigen::Matrix<double, 3, kBodyVertexCount>;

/// Fills `cones` with the segments of body_segments() whose two vertices are present (finite),
/// radii from `size`, in segment order. Reuses `cones`' storage: no allocation once it holds 16.
void body_cones(const BodyVertexMatrix& vertices_mm, const BodySize& size,
                std::vector<TruncatedCone>& cones);
std::vector<TruncatedCone> body_cones(const BodyVertexMatrix& vertices_mm, const BodySize& size);

/// Frame `frame` of a vertex clip (point names from body_vertex_names(), as body_vertices()
/// makes; other points are ignored) as a vertex matrix; vertices the clip lacks are NaN.
/// Throws InvalidArgument when the frame is out of range or the clip holds no body vertex.
BodyVertexMatrix body_vertex_matrix(const MotionClip& vertex_clip, Eigen::Index frame);

}  // namespace duet
