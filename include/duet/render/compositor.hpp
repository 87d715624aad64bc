// Putting the character into the footage (thesis §6.4, docs/render.md §Compositing; per-frame
// cost for the live loop of docs/pipeline.md): B's shaded cones drawn through the calibrated camera
// over a video frame, with a soft ground shadow and occlusion by the tracked real person (depth
// from A's body model, mask from A's silhouette).
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <span>
#include <string>
#include <vector>

#include "duet/render/body_cones.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/vision/camera.hpp"

namespace duet {

/// Options of a Compositor. World frame: +Y up, the ground the plane y = ground_height_mm (the
/// convention of the camera rig and of scene normalisation, which keeps ground height).
struct CompositorOptions {
  /// The character's look. shading.light_direction (world, pointing from the surface towards
  /// the light; any length) lights the cones (Lambert) and casts the ground shadow.
  ShadingOptions shading;
  double ground_height_mm = 0.0;
  /// Darkening at the centre of the shadow: a pixel of full shadow coverage c = 1 becomes
  /// frame · (1 − opacity · c). In [0, 1]; 0 draws no shadow.
  double shadow_opacity = 0.45;
  /// Standard deviation (px) of the Gaussian blur of the shadow footprint; 0 gives a hard edge.
  double shadow_softness_px = 3.0;
  /// Points on each end circle of a cone when its shadow is outlined (≥ 4). With n points the
  /// footprint's edge lies within r·(1 − cos(π/n)) of the exact one (0.5 % of r for n = 32).
  int shadow_circle_points = 32;
  /// Every problem: opacity outside [0, 1], negative or non-finite softness, too few circle
  /// points, a non-finite ground, ambient outside [0, 1], a zero or non-finite light, or a light
  /// at or below the horizon (light_direction.y ≤ 0) while the shadow is on.
  std::vector<std::string> problems() const;
  void validate() const;  ///< throws InvalidArgument listing every problem
};

/// What one composite() call produced; every image is camera.height × camera.width and is
/// reused (not reallocated) from call to call when the caller keeps the object.
struct CompositeLayers {
  cv::Mat image;           ///< CV_8UC3 BGR: the composite
  cv::Mat character_mask;  ///< CV_8U, 255 where the character's shaded pixels were drawn
  cv::Mat occluded;        ///< CV_8U, 255 where the character is hidden by the real person
  cv::Mat shadow;          ///< CV_8U, shadow coverage c·255 as applied (0 on the person)
  cv::Mat person_region;   ///< CV_8U, 255 where the real person is (silhouette, else rendered)
  /// Exact cast of the character alone: mask, depth (camera z, mm; +inf where empty), label;
  /// colour is left empty (the shaded pixels are in `image`).
  RenderedBody character;
  /// Exact cast of the person's cones: mask, depth, label (no cones: empty mask, depth +inf).
  RenderedBody person;
};

/// Draws a character's cones into video frames through one camera.
///
/// Per frame, in this order:
/// 1. shadow: every character cone is projected onto the ground along the light (each end
///    circle sampled at shadow_circle_points points, p ↦ p − ((p_y − g)/L_y)·L), the convex hull
///    of each cone's shadow points is drawn through the camera, the union blurred by
///    shadow_softness_px, and the frame darkened by opacity · coverage — except on the person
///    region (the real person stands in front of the ground behind them);
/// 2. the character: BodyRenderer::shade over the darkened frame (so it is drawn over its own
///    shadow), light from shading.light_direction;
/// 3. occlusion: wherever the person's rendered depth is smaller than the character's AND the
///    pixel is in the person region — the silhouette mask when one is given (> 127 is person),
///    else the person's rendered mask — the real frame's pixel is kept.
/// Invariant: holds a validated camera (and the renderer's ray table) and validated options.
/// composite() is const and keeps no state between frames, so one Compositor may serve many
/// threads, each with its own CompositeLayers.
class Compositor {
 public:
  /// Throws InvalidArgument for an invalid camera or options.
  explicit Compositor(const Camera& camera, CompositorOptions options = {});

  const Camera& camera() const { return renderer_.camera(); }
  const CompositorOptions& options() const { return options_; }
  /// Replaces the options (validated; throws InvalidArgument and keeps the old ones).
  void set_options(const CompositorOptions& options);
  const BodyRenderer& renderer() const { return renderer_; }

  /// Composites one frame. `frame`: CV_8UC3 of the camera's size. `character`: B's cones (may be
  /// empty: the frame is copied). `person`: A's cones (may be empty: nothing occludes).
  /// `person_mask`: empty, or CV_8U of the camera's size (> 127 is the person).
  /// Throws DimensionError for an image of another size, InvalidArgument for another type.
  void composite(const cv::Mat& frame, std::span<const TruncatedCone> character,
                 std::span<const TruncatedCone> person, const cv::Mat& person_mask,
                 CompositeLayers& out) const;
  CompositeLayers composite(const cv::Mat& frame, std::span<const TruncatedCone> character,
                            std::span<const TruncatedCone> person = {},
                            const cv::Mat& person_mask = cv::Mat()) const;

  /// The shadow footprint alone, before blurring: CV_8U, 255 inside the union of the cones'
  /// ground shadows as seen by the camera. Cones with a shadow point behind the camera are left
  /// out. Reuses `footprint`'s storage.
  void shadow_footprint(std::span<const TruncatedCone> character, cv::Mat& footprint) const;

  /// Where a world point's shadow falls on the ground: p − ((p_y − g)/L_y)·L, L the light.
  Eigen::Vector3d ground_shadow_of(const Eigen::Vector3d& point_mm) const;

 private:
  BodyRenderer renderer_;
  CompositorOptions options_;
  Eigen::Vector3d light_;  // unit, towards the light
};

}  // namespace duet
