// `duet silhouettes --video V [--background FRAMES|median] [--method horprasert|mog2]
//  --out DIR|VIDEO [--json]`: background subtraction of every frame (thesis §5.3.4). Masks are
// white (255) on black; written as DIR/frame_000000.png… or one video, atomically (a temporary
// folder or file renamed into place when every frame is done).
#include <fmt/format.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"
#include "duet/pipeline/silhouette_extraction.hpp"
#include "duet/vision/video_io.hpp"

namespace duet::cli {
namespace {

// The library's defaults, so the command's are the same.
const SilhouetteExtractionOptions kDefaults;

struct SilhouettesArgs {
  std::string video;
  std::string background = "median";
  std::string method = kDefaults.background_model.method;
  std::string out;
  int median_frames = kDefaults.background_model.median_frames;
  double detection_rate = kDefaults.background_model.horprasert.detection_rate;
  int open_radius = kDefaults.background_model.cleanup.open_radius_px;
  int close_radius = kDefaults.background_model.cleanup.close_radius_px;
  long max_frames = kDefaults.max_frames;
  bool json = false;
};

SilhouetteExtractionOptions to_options(const SilhouettesArgs& a) {
  SilhouetteExtractionOptions o;
  o.footage = a.video;
  o.background_model.method = a.method;
  if (a.background != "median") o.background_model.background = a.background;
  o.background_model.median_frames = a.median_frames;
  o.background_model.horprasert.detection_rate = a.detection_rate;
  o.background_model.cleanup = MaskCleanup{a.open_radius, a.close_radius};
  o.max_frames = a.max_frames;
  return o;
}

// The library checks the values; the command adds its flags' names.
void validate(const SilhouetteExtractionOptions& options) {
  std::vector<std::string> problems;
  for (const std::string& p : options.problems())
    problems.push_back(
        with_flag_names(p, {{"background_model: method", "--method"},
                            {"background_model: median_frames", "--median-frames"},
                            {"background_model: horprasert: detection_rate", "--detection-rate"},
                            {"background_model: cleanup: open_radius_px", "--open"},
                            {"background_model: cleanup: close_radius_px", "--close"},
                            {"max_frames", "--max-frames"}}));
  throw_problems("silhouettes", problems);
}

void run(const SilhouettesArgs& a) {
  const SilhouetteExtractionOptions options = to_options(a);
  validate(options);
  const std::filesystem::path out_path(a.out);
  std::unique_ptr<VideoFileWriter> video;
  std::unique_ptr<AtomicOutputPath> folder;
  if (!is_video_path(out_path)) {
    folder = std::make_unique<AtomicOutputPath>(out_path);
    std::filesystem::create_directories(folder->temporary());
  }
  std::optional<ProgressBar> progress;
  const auto on_mask = [&](const cv::Mat& mask, const SilhouetteProgress& p) {
    if (!progress) progress.emplace("silhouettes", p.frames_expected);
    if (folder) {
      const auto file = folder->temporary() / fmt::format("frame_{:06d}.png", p.frames_done - 1);
      if (!cv::imwrite(file.string(), mask))
        throw IoError(fmt::format("{}: cannot write", file.string()));
    } else {
      if (!video)
        video = open_video(out_path, p.footage_fps > 0 ? p.footage_fps : 30.0, mask.size(), false);
      video->write(mask);
    }
    progress->update(p.frames_done);
  };
  const SilhouetteExtraction done = extract_silhouettes(options, on_mask);
  if (progress) progress->finish();
  if (folder) {
    // A folder cannot be renamed over a non-empty one: the old output goes only once the new one
    // is complete.
    if (std::filesystem::is_directory(out_path)) std::filesystem::remove_all(out_path);
    folder->commit();
  } else if (video) {
    video->commit();
  } else {
    throw InvalidArgument(fmt::format("silhouettes: {} holds no frames", a.video));
  }
  const double fps = done.seconds > 0 ? static_cast<double>(done.frames) / done.seconds : 0.0;
  if (a.json) {
    print_json({{"frames", done.frames},
                {"fps", fps},
                {"method", done.method},
                {"background", a.background},
                {"out", video ? video->path().string() : a.out},
                {"mean_foreground_fraction", done.mean_foreground_fraction}});
  } else {
    fmt::print("{}: {} silhouettes ({}, background {}), mean foreground {:.1f} %\n", a.out,
               done.frames, done.method, a.background, 100.0 * done.mean_foreground_fraction);
  }
}

void setup(CLI::App& root) {
  auto a = std::make_shared<SilhouettesArgs>();
  auto* command = root.add_subcommand(
      "silhouettes", "Subtract the background of a video: one silhouette mask per frame");
  command->add_option("--video", a->video, "video file, or folder of images in name order")
      ->required();
  command->add_option("--background", a->background,
                      "background-only frames (video or folder), or 'median': a robust temporal "
                      "median of the video itself (default)");
  command->add_option("--method", a->method, "horprasert (default) or mog2");
  command
      ->add_option("--out", a->out,
                   "folder for PNG masks, or a video (.avi, .mp4, .mkv, .mov); replaced")
      ->required();
  command->add_option(
      "--median-frames", a->median_frames,
      fmt::format("frames spread over the video for 'median', ≥ 3 (default {})", a->median_frames));
  command->add_option("--detection-rate", a->detection_rate,
                      fmt::format("Horprasert's target detection rate r in (0.5, 1) (default {})",
                                  a->detection_rate));
  command->add_option("--open", a->open_radius,
                      fmt::format("opening radius, px (0 = off; default {})", a->open_radius));
  command->add_option("--close", a->close_radius,
                      fmt::format("closing radius, px (0 = off; default {})", a->close_radius));
  command->add_option("--max-frames", a->max_frames, "stop after this many frames (0 = all)");
  command->add_flag("--json", a->json,
                    "print frames, fps and the mean foreground fraction as JSON");
  command->callback([a] { run(*a); });
}

}  // namespace

DUET_REGISTER_COMMAND(51, silhouettes, setup);

}  // namespace duet::cli
