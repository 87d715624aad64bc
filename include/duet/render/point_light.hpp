// Point-light rendering (thesis §6.7, Fig. 6.20): the joints of one or two
// people drawn through a camera as discs on black, and a fixed camera that frames both people
// over a whole clip, so that observers judge the motion from the points alone.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "duet/io/motion_clip.hpp"
#include "duet/vision/camera.hpp"

namespace duet {

/// How the points are drawn. Colours are BGR. By default both people are white, so that an
/// observer cannot tell which one is generated; `colour_b` differs only when asked for.
struct PointLightStyle {
  double radius_px = 4.0;             ///< disc radius in pixels (> 0)
  cv::Vec3b colour_a{255, 255, 255};  ///< person 0
  cv::Vec3b colour_b{255, 255, 255};  ///< every later person
  cv::Vec3b background{0, 0, 0};
  bool antialias = true;  ///< soft disc edges (sub-pixel centres either way)
  /// Every problem: a radius ≤ 0 or not finite.
  std::vector<std::string> problems() const;
  void validate() const;  ///< throws InvalidArgument listing every problem
};

/// Draws one frame: `people[k]` holds person k's points as columns (world, mm). Points that are
/// NaN or behind the camera are skipped; each disc is centred on camera.project(point), to
/// 1/16 pixel. Returns a camera.height × camera.width CV_8UC3 image.
cv::Mat render_point_light(const Camera& camera, const std::vector<Eigen::Matrix3Xd>& people,
                           const PointLightStyle& style = {});

/// Point p of frame f of a clip as a 3 × P matrix (the columns render_point_light takes).
Eigen::Matrix3Xd frame_points(const MotionClip& clip, Eigen::Index frame);

/// A fixed pinhole camera (no distortion) of width × height that sees every finite point of
/// every clip, every frame: it looks horizontally (Y up) at the centre of all points, from the
/// side of the line joining the first clip's mean position to the last's (so two people facing
/// each other are seen side by side, not one behind the other; from +Z looking towards −Z when
/// they stand at the same place), at a distance of 3× the points' extent, and its focal length
/// puts the outermost point `margin` (fraction of the half-size) inside the border. Throws
/// InvalidArgument when there is no finite point or the sizes are not positive.
Camera framing_camera(const std::vector<const MotionClip*>& clips, int width, int height,
                      double margin = 0.1);

}  // namespace duet
