// The tracker's hot path (the weights of docs/track.md §Energy): pixel points along the projected
// cone outlines (edge term) and inside the projected cones (region term), allocation-free with a
// workspace.
#pragma once

#include <opencv2/core/types.hpp>
#include <span>
#include <vector>

#include "duet/render/body_cones.hpp"
#include "duet/render/cone_projection.hpp"
#include "duet/vision/camera.hpp"

namespace duet {

/// Reusable scratch and output of sample_points(). After a call, `edge` and `interior` hold the
/// points of every visible cone in cone order, edge_count / interior_count per cone (sub-pixel
/// positions; they may lie outside the image, where a look-up should count them as
/// background). `projected` holds each cone's projection. Storage is kept between calls, so
/// once it has grown, a call allocates nothing.
struct SampleWorkspace {
  std::vector<cv::Point2f> edge;
  std::vector<cv::Point2f> interior;
  std::vector<ProjectedCone> projected;
  // Fixed unit patterns, rebuilt only when the counts change.
  int pattern_edge_count = -1;
  int pattern_interior_count = -1;
  std::vector<float> edge_t;               // along a side, in (0, 1)
  std::vector<cv::Point2f> edge_ring;      // unit circle, for end-on cones
  std::vector<cv::Point2f> interior_ts;    // (t along the axis, s across in [0, 1])
  std::vector<cv::Point2f> interior_disc;  // unit disc (Vogel's spiral), for end-on cones
};

/// Samples the cones' projections (ProjectedCone's approximation).
///
/// Edge points: a cone's two side segments get edge_count points between them (the "+" side
/// the first ⌈n/2⌉), evenly spaced at the centres of equal steps; the end arcs are not sampled
/// (at joints they lie inside the body, where the edge map says nothing). An end-on cone
/// (`contained`) gets its points evenly around its outer ellipse instead.
/// Interior points: a fixed low-discrepancy pattern (t_j = (j + ½)/n along the axis, s_j the
/// golden-ratio sequence across) placed in the quadrilateral of the four tangent points, so
/// every point is inside the outline; an end-on cone gets Vogel's spiral in its outer ellipse.
/// Points are deterministic (no random draws). Invisible cones contribute nothing.
void sample_points(const Camera& camera, std::span<const TruncatedCone> cones, int edge_count,
                   int interior_count, SampleWorkspace& workspace);

}  // namespace duet
