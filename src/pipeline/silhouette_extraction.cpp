#include "duet/pipeline/silhouette_extraction.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>

#include "duet/io/error.hpp"
#include "duet/vision/video_io.hpp"

namespace duet {

std::vector<std::string> SilhouetteExtractionOptions::problems() const {
  std::vector<std::string> out;
  if (footage.empty()) out.emplace_back("footage must name a video or a folder of frames");
  for (const std::string& p : background_model.problems()) out.push_back("background_model: " + p);
  if (max_frames < 0) out.push_back(fmt::format("max_frames must be ≥ 0, got {}", max_frames));
  return out;
}

void SilhouetteExtractionOptions::validate() const { throw_problems("silhouettes", problems()); }

SilhouetteExtraction extract_silhouettes(const SilhouetteExtractionOptions& options,
                                         const SilhouetteCallback& on_mask) {
  options.validate();
  FrameSource source(options.footage);
  const auto model = trained_background(options.background_model, options.footage);
  SilhouetteExtraction out;
  out.footage_fps = source.fps();
  out.method = model->name();
  SilhouetteProgress progress;
  progress.footage_fps = out.footage_fps;
  progress.frames_expected = source.frame_count();
  if (options.max_frames > 0)
    progress.frames_expected = progress.frames_expected >= 0
                                   ? std::min(progress.frames_expected, options.max_frames)
                                   : options.max_frames;
  cv::Mat frame, mask;
  double foreground = 0.0;
  const auto start = std::chrono::steady_clock::now();
  while ((options.max_frames == 0 || out.frames < options.max_frames) && source.read(frame)) {
    model->silhouette(frame, mask);
    foreground += static_cast<double>(cv::countNonZero(mask)) / static_cast<double>(mask.total());
    progress.frames_done = ++out.frames;
    if (on_mask) on_mask(mask, progress);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (out.frames > 0) out.mean_foreground_fraction = foreground / static_cast<double>(out.frames);
  return out;
}

}  // namespace duet
