#include "duet/render/synthetic_footage.hpp"

#include <fmt/format.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "duet/io/error.hpp"
#include "duet/vision/video_io.hpp"

namespace duet {

std::vector<std::string> SilhouetteNoise::problems() const {
  std::vector<std::string> out;
  if (!(flip_probability >= 0.0 && flip_probability <= 1.0))
    out.push_back(fmt::format("flip probability must be in [0, 1], got {}", flip_probability));
  if (!(blur_sigma_px >= 0.0) || !std::isfinite(blur_sigma_px))
    out.push_back(fmt::format("blur sigma must be finite and ≥ 0 px, got {}", blur_sigma_px));
  return out;
}

RenderedBody render_synthetic_frame(const BodyRenderer& renderer,
                                    const BodyVertexMatrix& vertices_mm, const BodySize& size,
                                    const ShadingOptions& shading, const SilhouetteNoise& noise,
                                    std::mt19937_64& rng, const cv::Mat& background,
                                    std::vector<TruncatedCone>& cones) {
  body_cones(vertices_mm, size, cones);
  RenderedBody rendered = renderer.shade(cones, shading, background);
  if (!noise.is_none())
    add_silhouette_noise(rendered.mask, noise.flip_probability, noise.blur_sigma_px, rng);
  return rendered;
}

std::vector<std::string> SyntheticFootageOptions::problems() const {
  std::vector<std::string> out;
  for (const std::string& p : noise.problems()) out.push_back("noise: " + p);
  if (!shading.light_direction.allFinite() || !(shading.light_direction.norm() > 0.0))
    out.push_back(fmt::format("light direction must be a finite non-zero vector, got ({}, {}, {})",
                              shading.light_direction.x(), shading.light_direction.y(),
                              shading.light_direction.z()));
  if (!(shading.ambient >= 0.0 && shading.ambient <= 1.0))
    out.push_back(fmt::format("ambient must be in [0, 1], got {}", shading.ambient));
  return out;
}

void SyntheticFootageOptions::validate() const { throw_problems("synthetic footage", problems()); }

SyntheticFootage render_synthetic_footage(const Camera& camera, const MotionClip& vertices,
                                          const SyntheticFootageOptions& options,
                                          const SyntheticFrameCallback& on_frame) {
  options.validate();
  const Eigen::Index pelvis = vertices.index_of("pelvis");
  // Fails before any frame on a clip that is not the body vertices.
  if (vertices.frames() > 0) (void)body_vertex_matrix(vertices, 0);
  const BodyRenderer renderer(camera);
  const cv::Size size(camera.width, camera.height);
  std::optional<FrameSource> background;
  if (!options.background.empty()) background.emplace(options.background);
  std::mt19937_64 rng(options.seed);
  std::vector<TruncatedCone> cones;
  SyntheticFootage out;
  cv::Mat frame;
  for (Eigen::Index f = 0; f < vertices.frames(); ++f) {
    if (background) {
      if (!background->read(frame)) {
        background.emplace(options.background);
        out.background_looped = true;
        if (!background->read(frame))
          throw IoError(fmt::format("{}: cannot read a frame", options.background.string()));
      }
      if (frame.size() != size) {
        cv::resize(frame, frame, size);
        out.background_resized = true;
      }
    }
    const RenderedBody rendered =
        render_synthetic_frame(renderer, body_vertex_matrix(vertices, f), options.body_size,
                               options.shading, options.noise, rng, frame, cones);
    if (pelvis >= 0) {
      const Eigen::Vector2d p = camera.project(vertices.point(f, pelvis));
      if (!(p.x() >= 0 && p.y() >= 0 && p.x() < camera.width && p.y() < camera.height))
        ++out.pelvis_out_of_view;
    }
    ++out.frames;
    if (on_frame) on_frame(static_cast<long>(f), rendered.mask, rendered.colour);
  }
  return out;
}

}  // namespace duet
