// `duet synth --motion FILE --camera cam.json --out DIR|VIDEO …`: synthetic frames with ground
// truth (thesis §5.3.6): the body model of a mocap trial rendered through
// a camera — exact silhouettes (white on black), Lambert-shaded frames over a background video
// or grey, and the 20 true vertices as pose CSV. Silhouette noise model: add_silhouette_noise.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "command.hpp"
#include "common.hpp"
#include "duet/body/body_model.hpp"
#include "duet/io/atomic_file.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/render/synthetic_footage.hpp"
#include "duet/vision/camera.hpp"
#include "scene.hpp"

namespace duet::cli {
namespace {

namespace fs = std::filesystem;

struct SynthArgs {
  std::string motion;
  std::string camera;
  std::string background;
  std::string out;
  double noise = 0.0;
  double blur = 0.0;
  std::uint64_t seed = 1;
  double fps = 30.0;
  long frames = 0;
  long drop_first = 0;
  std::string place;
  BodySizeFlags body_size;
  std::string light = default_light_text();
  bool force = false;
  bool json = false;
  MotionReadFlags read;
};

// The library's options the flags give (the light only where it parses).
SyntheticFootageOptions to_options(const SynthArgs& args) {
  SyntheticFootageOptions o;
  o.noise.flip_probability = args.noise;
  o.noise.blur_sigma_px = args.blur;
  o.seed = args.seed;
  if (std::array<double, 3> light{}; parse_triple(args.light, light))
    o.shading.light_direction = Eigen::Vector3d(light[0], light[1], light[2]);
  o.background = args.background;
  return o;
}

void validate(const SynthArgs& args, const SyntheticFootageOptions& options) {
  std::string problems;
  std::array<double, 3> triple{};
  if (!(args.fps > 0.0)) problems += fmt::format("; --fps must be positive, got {}", args.fps);
  for (const std::string& p : options.problems())
    problems += "; " + with_flag_names(p, {{"noise: flip probability", "--noise"},
                                           {"noise: blur sigma", "--blur"},
                                           {"light direction", "--light"}});
  if (args.frames < 0) problems += fmt::format("; --frames must be ≥ 0, got {}", args.frames);
  if (args.drop_first < 0)
    problems += fmt::format("; --drop-first must be ≥ 0, got {}", args.drop_first);
  check_body_size_flags(args.body_size, problems);
  if (!args.place.empty() && !parse_triple(args.place, triple))
    problems += fmt::format("; --place wants x,z,heading (mm, mm, degrees), got '{}'", args.place);
  if (!parse_triple(args.light, triple))
    problems += fmt::format("; --light wants x,y,z, got '{}'", args.light);
  const fs::path out(args.out);
  if (!is_video_path(out) && fs::exists(out) && !fs::is_directory(out))
    problems += fmt::format("; --out '{}' exists and is not a folder", args.out);
  if (!is_video_path(out) && fs::is_directory(out) && !fs::is_empty(out) && !args.force)
    problems += fmt::format("; --out folder '{}' is not empty (--force replaces it)", args.out);
  if (!problems.empty()) throw InvalidArgument("synth" + problems);
}

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void write(long frame, const cv::Mat& silhouette, const cv::Mat& shaded) = 0;
};

class FolderSink : public FrameSink {
 public:
  explicit FolderSink(fs::path root) : root_(std::move(root)) {
    fs::create_directories(root_ / "silhouettes");
    fs::create_directories(root_ / "frames");
  }
  void write(long frame, const cv::Mat& silhouette, const cv::Mat& shaded) override {
    const std::string name = fmt::format("{:06d}.png", frame);
    for (const auto& [folder, image] :
         {std::pair{"silhouettes", &silhouette}, std::pair{"frames", &shaded}}) {
      const fs::path path = root_ / folder / name;
      if (!cv::imwrite(path.string(), *image))
        throw IoError(fmt::format("cannot write {}", path.string()));
    }
  }

 private:
  fs::path root_;
};

class VideoSink : public FrameSink {
 public:
  VideoSink(const fs::path& shaded, const fs::path& silhouettes, double fps, cv::Size size)
      : shaded_(open_video(shaded, fps, size)), silhouettes_(open_video(silhouettes, fps, size)) {}
  void write(long, const cv::Mat& silhouette, const cv::Mat& shaded) override {
    silhouettes_->write(silhouette);
    shaded_->write(shaded);
  }
  void commit() {
    shaded_->commit();
    silhouettes_->commit();
  }

 private:
  std::unique_ptr<VideoFileWriter> shaded_;
  std::unique_ptr<VideoFileWriter> silhouettes_;
};

void run(const SynthArgs& args) {
  SyntheticFootageOptions options = to_options(args);
  validate(args, options);
  const Camera camera = read_camera(args.camera);

  const auto loaded = read_motion_reporting(args.motion, args.read);
  MotionClip clip = loaded.clip;
  if (args.drop_first >= clip.frames())
    throw InvalidArgument(fmt::format("synth: --drop-first {} leaves no frames of {} in {}",
                                      args.drop_first, clip.frames(), args.motion));
  clip = slice_frames(clip, args.drop_first);
  if (std::abs(clip.fps - args.fps) > 1e-9) clip = resample(clip, args.fps);
  const auto mapping = find_vertex_mapping(clip.point_names);
  if (!mapping)
    throw InvalidArgument(fmt::format(
        "synth: no built-in body mapping fits the point names of {} (CMU BVH/ASF, hhi or body "
        "vertices)",
        args.motion));
  MotionClip vertices = body_vertices(clip, *mapping);
  if (!args.place.empty()) {
    std::array<double, 3> place{};
    parse_triple(args.place, place);
    vertices = transformed(vertices, placement(vertices, place[0], place[1], place[2]));
  }
  if (args.frames > 0 && args.frames < vertices.frames())
    vertices = slice_frames(vertices, 0, args.frames);
  options.body_size = body_size_from(args.body_size);

  const fs::path out(args.out);
  const bool to_video = is_video_path(out);
  FolderGuard temporary;
  std::unique_ptr<FrameSink> sink;
  VideoSink* video = nullptr;
  fs::path truth_path;
  if (to_video) {
    const fs::path stem = out.parent_path() / out.stem();
    auto v = std::make_unique<VideoSink>(
        out, fs::path(stem.string() + "_silhouettes" + out.extension().string()), args.fps,
        cv::Size(camera.width, camera.height));
    video = v.get();
    sink = std::move(v);
    truth_path = stem.string() + "_truth.csv";
  } else {
    const fs::path absolute = fs::absolute(out).lexically_normal();
    temporary.path = absolute.parent_path() /
                     fmt::format(".{}.tmp-{}", absolute.filename().string(), ::getpid());
    fs::remove_all(temporary.path);
    sink = std::make_unique<FolderSink>(temporary.path);
    truth_path = temporary.path / "truth.csv";
  }

  ProgressBar progress("synth", static_cast<long>(vertices.frames()));
  const SyntheticFootage done = render_synthetic_footage(
      camera, vertices, options, [&](long f, const cv::Mat& silhouette, const cv::Mat& shaded) {
        sink->write(f, silhouette, shaded);
        progress.update(f + 1);
      });
  progress.finish();
  if (done.background_looped)
    warn(fmt::format("the background {} is shorter than the motion; it was looped",
                     args.background));
  if (done.background_resized)
    warn(fmt::format("background frames were resized to the camera's {}×{}", camera.width,
                     camera.height));
  if (done.pelvis_out_of_view > 0)
    warn(
        fmt::format("the pelvis is outside the image in {} of {} frames; --place x,z,heading puts "
                    "the person where the camera sees them",
                    done.pelvis_out_of_view, vertices.frames()));

  write_pose_csv(truth_path, vertices);
  if (to_video) {
    video->commit();
  } else {
    write_camera(temporary.path / "camera.json", camera);
    if (fs::exists(out)) fs::remove_all(out);  // validated: empty, or --force
    fs::rename(temporary.path, out);
    temporary.keep = true;
    truth_path = out / "truth.csv";
  }
  if (args.json) {
    nlohmann::json report = {{"frames", vertices.frames()},
                             {"fps", args.fps},
                             {"width", camera.width},
                             {"height", camera.height},
                             {"out", out.string()},
                             {"truth", truth_path.string()},
                             {"noise_flip_probability", args.noise},
                             {"blur_sigma_px", args.blur},
                             {"seed", args.seed},
                             {"body_height_mm", options.body_size.height_mm},
                             {"frames_out_of_view", done.pelvis_out_of_view}};
    print_json(report);
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<SynthArgs>();
  auto* command = root.add_subcommand(
      "synth",
      "Render synthetic frames of a motion through a camera: silhouettes, shaded frames, truth");
  command->add_option("--motion", args->motion, "motion file (any format duet reads)")->required();
  command->add_option("--camera", args->camera, "camera file (JSON)")->required();
  command
      ->add_option("--out", args->out,
                   "output folder (silhouettes/*.png, frames/*.png, truth.csv, camera.json), "
                   "or a video (.mp4/.avi: also <stem>_silhouettes.<ext>, <stem>_truth.csv)")
      ->required();
  command->add_option("--background", args->background,
                      "video whose frames are the background of the shaded frames (default grey)");
  command->add_option("--noise", args->noise,
                      "probability that each silhouette pixel is flipped (salt and pepper)");
  command->add_option("--blur", args->blur,
                      "Gaussian blur of the (noisy) silhouette, standard deviation in px");
  command->add_option("--seed", args->seed, "seed of the noise generator (default 1)");
  command->add_option("--fps", args->fps, "frame rate of the frames (default 30)");
  command->add_option("--frames", args->frames, "render at most this many frames (0: all)");
  command->add_option("--drop-first", args->drop_first,
                      "drop this many source frames first (1 for the CMU BVH T-pose)");
  command->add_option("--place", args->place,
                      "x,z,heading: normalise the motion (root at the origin facing +Z at frame "
                      "0), then turn it by heading degrees about Y and move it to (x, 0, z) mm");
  add_body_size_flags(command, args->body_size);
  command->add_option(
      "--light", args->light,
      fmt::format("direction towards the light, world x,y,z (default {})", args->light));
  command->add_flag("--force", args->force, "replace a non-empty output folder");
  command->add_flag("--json", args->json, "print a JSON summary on standard output");
  add_motion_read_flags(command, args->read);
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(52, synth, setup);

}  // namespace duet::cli
