// Making cameras without a calibration: a pinhole placed in the world and aimed at a point, for
// synthetic frames and tests (thesis §5.3.6: rendered through a known camera).
#pragma once

#include <Eigen/Core>
#include <opencv2/core/types.hpp>

#include "duet/vision/camera.hpp"

namespace duet {

/// A distortion-free camera of the given size and focal length (pixels; principal point at the
/// image centre) at `centre_mm`, looking at `target_mm`, with the world's +Y up in the image.
/// Throws InvalidArgument when the view direction is vertical or the sizes are not positive.
Camera look_at_camera(int width, int height, double focal_px, const Eigen::Vector3d& centre_mm,
                      const Eigen::Vector3d& target_mm);

/// The camera that sees exactly the pixels of `crop` of `camera`'s image (same pose, lens and
/// distortion; the principal point moves by the crop's corner): pixel p of the crop is pixel
/// p + crop.tl() of the original. Throws InvalidArgument when the crop is empty or leaves the
/// image.
Camera cropped_camera(const Camera& camera, const cv::Rect& crop);

}  // namespace duet
