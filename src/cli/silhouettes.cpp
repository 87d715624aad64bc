// `duet silhouettes --video V [--background FRAMES|median] [--method horprasert|mog2]
//  --out DIR|VIDEO [--json]`: background subtraction of every frame (thesis §5.3.4). Masks are
// white (255) on black; written as DIR/frame_000000.png… or one video, atomically (a temporary
// folder or file renamed into place when every frame is done).
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"
#include "duet/vision/background.hpp"
#include "duet/vision/video_io.hpp"

namespace duet::cli {
namespace {

struct SilhouettesArgs {
  std::string video;
  std::string background = "median";
  std::string method = "horprasert";
  std::string out;
  int median_frames = 50;
  double detection_rate = 0.999;
  int open_radius = 1;
  int close_radius = 2;
  long max_frames = 0;
  bool json = false;
};

// A video output (VideoFileWriter picks its codec by the name), or else a folder of PNGs.
bool is_video_output(const std::filesystem::path& out) {
  std::string ext = out.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".avi" || ext == ".mp4" || ext == ".mkv";
}

void validate(const SilhouettesArgs& a) {
  std::vector<std::string> problems;
  if (a.method != "horprasert" && a.method != "mog2") {
    problems.push_back(fmt::format("--method must be horprasert or mog2 (got '{}')", a.method));
  }
  if (a.median_frames < 3)
    problems.push_back(fmt::format("--median-frames must be ≥ 3 (got {})", a.median_frames));
  if (!(a.detection_rate > 0.5 && a.detection_rate < 1.0)) {
    problems.push_back(
        fmt::format("--detection-rate must be in (0.5, 1) (got {})", a.detection_rate));
  }
  if (a.open_radius < 0 || a.close_radius < 0)
    problems.push_back("--open and --close radii must be ≥ 0");
  if (a.max_frames < 0) problems.push_back("--max-frames must be ≥ 0");
  if (!problems.empty()) {
    std::string all;
    for (const auto& p : problems) all += "; " + p;
    throw InvalidArgument("silhouettes" + all);
  }
}

std::unique_ptr<BackgroundSubtractor> trained_model(const SilhouettesArgs& a) {
  std::unique_ptr<BackgroundSubtractor> model;
  if (a.method == "horprasert") {
    HorprasertOptions options;
    options.detection_rate = a.detection_rate;
    model = std::make_unique<HorprasertBackground>(options);
  } else {
    model = std::make_unique<Mog2Background>();
  }
  model->cleanup = MaskCleanup{a.open_radius, a.close_radius};
  if (a.background == "median") {
    model->train(sample_frames(a.video, a.median_frames), TrainingFrames::with_foreground);
  } else {
    // Background-only footage: up to 200 frames spread over it are plenty for E and s.
    model->train(sample_frames(a.background, 200), TrainingFrames::background_only);
  }
  return model;
}

void run(const SilhouettesArgs& a) {
  validate(a);
  FrameSource source(a.video);  // fails early, before training, on an unreadable video
  auto model = trained_model(a);
  const std::filesystem::path out_path(a.out);
  std::unique_ptr<VideoFileWriter> video;
  std::unique_ptr<AtomicOutputPath> folder;
  if (is_video_output(out_path)) {
    video = open_video(out_path, source.fps() > 0 ? source.fps() : 30.0, source.size(), false);
  } else {
    folder = std::make_unique<AtomicOutputPath>(out_path);
    std::filesystem::create_directories(folder->temporary());
  }
  long total = source.frame_count();
  if (a.max_frames > 0) total = total > 0 ? std::min(total, a.max_frames) : a.max_frames;
  ProgressBar progress("silhouettes", total);
  cv::Mat frame, mask;
  long frames = 0;
  double foreground_fraction = 0.0;
  const auto start = std::chrono::steady_clock::now();
  while ((a.max_frames == 0 || frames < a.max_frames) && source.read(frame)) {
    model->silhouette(frame, mask);
    foreground_fraction +=
        static_cast<double>(cv::countNonZero(mask)) / static_cast<double>(mask.total());
    if (video) {
      video->write(mask);
    } else {
      const auto file = folder->temporary() / fmt::format("frame_{:06d}.png", frames);
      if (!cv::imwrite(file.string(), mask))
        throw IoError(fmt::format("{}: cannot write", file.string()));
    }
    ++frames;
    progress.update(frames);
  }
  progress.finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (video) {
    video->commit();
  } else {
    // A folder cannot be renamed over a non-empty one: the old output goes only once the new one
    // is complete.
    if (std::filesystem::is_directory(out_path)) std::filesystem::remove_all(out_path);
    folder->commit();
  }
  const double mean_fraction = frames > 0 ? foreground_fraction / static_cast<double>(frames) : 0.0;
  if (a.json) {
    print_json({{"frames", frames},
                {"fps", seconds > 0 ? static_cast<double>(frames) / seconds : 0.0},
                {"method", model->name()},
                {"background", a.background},
                {"out", video ? video->path().string() : a.out},
                {"mean_foreground_fraction", mean_fraction}});
  } else {
    fmt::print("{}: {} silhouettes ({}, background {}), mean foreground {:.1f} %\n", a.out, frames,
               model->name(), a.background, 100.0 * mean_fraction);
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
      ->add_option("--out", a->out, "folder for PNG masks, or a video (.avi, .mp4, .mkv); replaced")
      ->required();
  command->add_option("--median-frames", a->median_frames,
                      "frames spread over the video for 'median' (default 50)");
  command->add_option("--detection-rate", a->detection_rate,
                      "Horprasert's target detection rate r (default 0.999)");
  command->add_option("--open", a->open_radius, "opening radius, px (0 = off; default 1)");
  command->add_option("--close", a->close_radius, "closing radius, px (0 = off; default 2)");
  command->add_option("--max-frames", a->max_frames, "stop after this many frames (0 = all)");
  command->add_flag("--json", a->json,
                    "print frames, fps and the mean foreground fraction as JSON");
  command->callback([a] { run(*a); });
}

}  // namespace

DUET_REGISTER_COMMAND(51, silhouettes, setup);

}  // namespace duet::cli
