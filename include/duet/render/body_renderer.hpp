// Rendering the body model through a camera (thesis §5.3.6 synthetic frames, §6.4 compositing):
// silhouette masks, depth, segment labels and Lambert-shaded colour of a set of truncated cones.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <random>
#include <span>
#include <vector>

#include "duet/render/body_cones.hpp"
#include "duet/render/cone_projection.hpp"
#include "duet/vision/camera.hpp"

namespace duet {

/// Lambert shading: colour · (ambient + (1 − ambient) · max(0, N·L)), N the outward surface
/// normal, L = light_direction normalised (world, pointing from the surface towards the light).
struct ShadingOptions {
  Eigen::Vector3d light_direction = Eigen::Vector3d(0.3, 1.0, -0.5);
  cv::Vec3b colour{60, 110, 200};  ///< BGR, OpenCV's order
  /// One colour per cone (same order as the cones) when its size equals the cone count.
  std::vector<cv::Vec3b> cone_colours;
  double ambient = 0.3;                 ///< in [0, 1]
  cv::Vec3b background{128, 128, 128};  ///< used where no background image is given
};

/// What an exact render produces; every image is camera.height × camera.width.
/// mask CV_8U (255 where a cone is hit), depth CV_32F (camera z of the nearest hit, mm; +inf
/// where empty), label CV_16S (index into the cone list of the nearest hit — map it to a
/// segment through TruncatedCone::segment; −1 where empty),
/// colour CV_8UC3 (BGR; only made by shade()).
struct RenderedBody {
  cv::Mat mask;
  cv::Mat depth;
  cv::Mat label;
  cv::Mat colour;
};

/// Renders cones through one camera.
///
/// Two renderers with different purposes:
/// * silhouette(): the fast approximate outline of cone_projection.hpp filled with
///   cv::fillConvexPoly (sub-pixel vertices) — the model the tracker's samples come from.
/// * cast() / depth() / shade(): exact per-pixel ray casting of every cone (lateral surface and
///   both end caps, solved as a quadratic per pixel and cone), with a depth test so the nearest
///   surface wins whatever the drawing order. Per-pixel code is needed here because depth and
///   normals vary across a cone; OpenCV's drawing has neither. Rays come from undistorted pixel
///   centres (integer coordinates), so lens distortion is exact too. Synthetic "camera" frames
///   use this one, so a tracker is not tested on its own approximation.
/// Invariant: holds a validated camera and its per-pixel ray table (made once, 8 bytes a pixel).
class BodyRenderer {
 public:
  /// Throws InvalidArgument if the camera is invalid (validate()).
  explicit BodyRenderer(const Camera& camera);
  const Camera& camera() const { return camera_; }

  /// CV_8U mask, 255 inside any projected cone outline (approximate, see ProjectedCone).
  void silhouette(std::span<const TruncatedCone> cones, cv::Mat& mask) const;
  cv::Mat silhouette(std::span<const TruncatedCone> cones) const;

  /// Exact mask, depth and label (colour left empty).
  RenderedBody cast(std::span<const TruncatedCone> cones) const;
  /// Exact mask, depth, label and shaded colour over `background` (CV_8UC3 of the camera's
  /// size; empty: options.background). Throws DimensionError for a background of another size.
  RenderedBody shade(std::span<const TruncatedCone> cones, const ShadingOptions& options,
                     const cv::Mat& background = cv::Mat()) const;

 private:
  // Casts every cone; when normals is non-null also fills world normals (CV_32FC3).
  void cast_into(std::span<const TruncatedCone> cones, RenderedBody& out, cv::Mat* normals) const;

  Camera camera_;
  cv::Mat rays_;  // CV_32FC2: undistorted normalised image coordinates (x/z, y/z) per pixel
};

/// One-shot conveniences (each makes a BodyRenderer; keep one for many frames).
cv::Mat render_silhouette(const Camera& camera, std::span<const TruncatedCone> cones);
cv::Mat render_depth(const Camera& camera, std::span<const TruncatedCone> cones);
RenderedBody render_shaded(const Camera& camera, std::span<const TruncatedCone> cones,
                           const ShadingOptions& options, const cv::Mat& background = cv::Mat());

/// Silhouette noise for synthetic frames (the model `duet synth --noise` documents):
/// 1. salt and pepper: every pixel is flipped (0 ↔ 255) independently with probability
///    flip_probability, the flipped pixels found by geometric skipping with `rng`, row-major;
/// 2. then, when blur_sigma_px > 0, a Gaussian blur of that standard deviation (pixels),
///    leaving grey levels along the boundary as a smoothed foreground mask has.
/// Throws InvalidArgument for a probability outside [0, 1] or a negative sigma.
void add_silhouette_noise(cv::Mat& mask, double flip_probability, double blur_sigma_px,
                          std::mt19937_64& rng);

}  // namespace duet
