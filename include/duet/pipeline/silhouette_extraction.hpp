// Background subtraction of a whole video or folder of frames (thesis §5.3.4; docs/pipeline.md):
// the background model trained, every frame's silhouette handed to the caller in order — what
// `duet silhouettes` does in one call.
#pragma once

#include <filesystem>
#include <functional>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "duet/vision/background.hpp"

namespace duet {

struct SilhouetteExtractionOptions {
  std::filesystem::path footage;  ///< a video, or a folder of images in name order
  BackgroundModelOptions background_model;
  long max_frames = 0;  ///< stop after this many frames (0: all)
  /// Every problem, each starting with its field's name ("background_model: …").
  std::vector<std::string> problems() const;
  void validate() const;  ///< throws InvalidArgument listing every problem
};

/// What an extraction did.
struct SilhouetteExtraction {
  long frames = 0;
  double footage_fps = 0.0;  ///< the footage's own rate (30 for a folder of images)
  std::string method;        ///< the background model's name
  /// Mean over the frames of the share of a frame's pixels that are foreground.
  double mean_foreground_fraction = 0.0;
  double seconds = 0.0;  ///< wall-clock time of the loop over the frames (training excluded)
};

/// Where the loop stands after a frame.
struct SilhouetteProgress {
  long frames_done = 0;
  long frames_expected = -1;  ///< −1 when the footage does not say
  double footage_fps = 0.0;
};

/// Called with each frame's silhouette (CV_8U, 255 on the person; the buffer is reused: copy it
/// to keep it), in order.
using SilhouetteCallback =
    std::function<void(const cv::Mat& mask, const SilhouetteProgress& progress)>;

/// Opens the footage (failing before any training on an unreadable input), trains the background
/// model and hands every frame's silhouette to `on_mask`. Throws InvalidArgument (bad options),
/// the readers' IoError / ParseError and DimensionError (frames of different sizes).
SilhouetteExtraction extract_silhouettes(const SilhouetteExtractionOptions& options,
                                         const SilhouetteCallback& on_mask);

}  // namespace duet
