// The image outline of a truncated cone seen through a Camera (docs/track.md §Energy: the
// projected cone outlines the tracker samples edges on, and the regions it samples silhouettes in).
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core/types.hpp>
#include <vector>

#include "duet/render/body_cones.hpp"
#include "duet/vision/camera.hpp"

namespace duet {

/// The projection of one truncated cone, in pixels.
///
/// Approximation (weak perspective per end disc): end disc i (radius r_i at camera depth z_i)
/// is drawn as an ellipse centred on the projected (distorted) disc centre p_i, with semi-axis
/// R_i = r_i·f/z_i across the projected axis (f = (fx + fy)/2) and R_i·c along it, where
/// c = |cos| of the angle between the cone axis and the viewing ray to the cone's middle (one
/// c for both ends, so the two ellipses are one affine image of two circles). The cone is the
/// convex hull of its end discs, so its outline is the convex hull of the two ellipses: two
/// tangent "side" segments plus the outer arc of each end ellipse. Seen side-on (c = 0) this is
/// the exact trapezoid of widths 2R_a, 2R_b; seen end-on (c = 1) the larger end's circle.
/// Neglected: the perspective change of depth across a disc (error ≈ r/z relative), the
/// tilt of each ellipse's axes away from the projected axis under perspective, and lens
/// distortion of the shape (only the centres are distorted).
///
/// Layout: index 0 is end a, 1 is end b. side_plus[i]/side_minus[i] are the tangent points on
/// end i of the side on the +across / −across side. When `contained`, one ellipse holds the
/// other (end-on view): the outline is ellipse `outer_end` alone and the sides are unused.
struct ProjectedCone {
  bool visible = false;  ///< false when an end disc is not wholly in front of the camera
  bool contained = false;
  int outer_end = 0;
  int segment = 0;
  std::array<Eigen::Vector2d, 2> centre_px;
  std::array<double, 2> radius_px{};  ///< R_i, semi-axis across the projected axis
  std::array<double, 2> depth_mm{};   ///< camera z of each end centre
  double aspect = 1.0;                ///< c: along-axis semi-axis / across semi-axis
  Eigen::Vector2d axis_dir = Eigen::Vector2d::UnitX();  ///< unit, from end a to end b
  Eigen::Vector2d across = Eigen::Vector2d::UnitY();    ///< axis_dir turned +90°
  double tangent_angle = 0.0;  ///< β: the sides' normals are (sin β, cos β) in (axis, across)
  std::array<Eigen::Vector2d, 2> side_plus;
  std::array<Eigen::Vector2d, 2> side_minus;

  /// Point of end ellipse i at angle θ (0 points along +axis_dir, π/2 along +across).
  Eigen::Vector2d ellipse_point(int end, double angle) const;
};

/// Projects a cone (see ProjectedCone for the approximation). Never throws; an end whose disc
/// reaches behind z = 1 mm makes the cone invisible.
ProjectedCone project_cone(const Camera& camera, const TruncatedCone& cone);

/// Appends the closed convex outline polygon (counter-clockwise in image axes or clockwise, as
/// the geometry gives; no point repeated) to `polygon`: the two sides and each end arc sampled
/// at `points_per_arc` >= 2 points. Nothing is appended for an invisible cone.
void append_outline(const ProjectedCone& projected, int points_per_arc,
                    std::vector<cv::Point2f>& polygon);

}  // namespace duet
