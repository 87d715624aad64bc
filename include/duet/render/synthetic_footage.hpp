// Synthetic footage of a known body (thesis §5.4's test frames; docs/render.md): a body-vertex
// clip drawn through a camera as exact silhouettes and Lambert-shaded frames, with optional
// silhouette noise and a looped background video — what `duet synth` writes and what the
// tracking benchmark (duet/track/tracking_evaluation.hpp) tracks.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <opencv2/core/mat.hpp>
#include <random>
#include <string>
#include <vector>

#include "duet/body/body_model.hpp"
#include "duet/io/motion_clip.hpp"
#include "duet/render/body_cones.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/vision/camera.hpp"

namespace duet {

/// The noise add_silhouette_noise adds to every synthetic silhouette.
struct SilhouetteNoise {
  double flip_probability = 0.0;  ///< per pixel, in [0, 1]
  double blur_sigma_px = 0.0;     ///< ≥ 0; 0: no blur
  bool is_none() const { return flip_probability == 0.0 && blur_sigma_px == 0.0; }
  /// Every problem ("flip probability must be in [0, 1], got 2").
  std::vector<std::string> problems() const;
};

/// One synthetic frame: the body's cones at `vertices_mm` with `size`, shaded over `background`
/// (the shading's background colour when empty), its silhouette with `noise` drawn from `rng`
/// (untouched when there is none). `cones` is scratch that keeps its allocation between frames.
RenderedBody render_synthetic_frame(const BodyRenderer& renderer,
                                    const BodyVertexMatrix& vertices_mm, const BodySize& size,
                                    const ShadingOptions& shading, const SilhouetteNoise& noise,
                                    std::mt19937_64& rng, const cv::Mat& background,
                                    std::vector<TruncatedCone>& cones);

struct SyntheticFootageOptions {
  BodySize body_size = default_body_size();
  ShadingOptions shading;
  SilhouetteNoise noise;
  std::uint64_t seed = 1;  ///< of the noise
  /// Video or folder of frames drawn behind the body, looped when shorter than the motion and
  /// resized to the camera's size; empty: the shading's background colour.
  std::filesystem::path background;
  /// Every problem, each starting with its field ("noise: …").
  std::vector<std::string> problems() const;
  void validate() const;  ///< throws InvalidArgument listing every problem
};

/// What a render did, for the caller's warnings.
struct SyntheticFootage {
  long frames = 0;
  long pelvis_out_of_view = 0;  ///< frames whose pelvis projects outside the image (or is NaN)
  bool background_looped = false;
  bool background_resized = false;
};

/// Called with each frame, in order: its index, the silhouette (CV_8U, 255 on the body) and the
/// shaded frame (CV_8UC3 BGR). The buffers are reused: copy them to keep them.
using SyntheticFrameCallback =
    std::function<void(long frame, const cv::Mat& silhouette, const cv::Mat& shaded)>;

/// Draws every frame of `vertices` (body_vertex_names() points, world mm) through `camera`.
/// Throws InvalidArgument (bad options, a clip without the body vertices), the background's
/// IoError / ParseError.
SyntheticFootage render_synthetic_footage(const Camera& camera, const MotionClip& vertices,
                                          const SyntheticFootageOptions& options,
                                          const SyntheticFrameCallback& on_frame);

}  // namespace duet
