// `duet composite --video V --camera cam.json --character B_FILE [--person A_FILE [--silhouettes
// DIR]] --out VIDEO …`: the character's body model drawn into the footage with a light, a soft
// ground shadow, and occlusion by the tracked real person (thesis §6.4; the Compositor).
//
// B_FILE and A_FILE are any motion file with a built-in body mapping (the pose CSV of the 20 body
// vertices that `duet track` and `duet respond` write, CMU BVH/ASF, hhi), in the camera's world
// (mm, Y up), resampled to the video's rate. Silhouettes: a folder of white-on-black images in
// name order (`duet silhouettes`' frame_NNNNNN.png, or `duet synth`'s folder with silhouettes/),
// or a video. Output: H.264 (avc1) where OpenCV's video back end has it, else MPEG-4 Part 2
// (mp4v), else Motion-JPEG in <stem>.avi; optional PNG frames. Everything is written to
// temporary names and renamed when the last frame is done.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>

#include "command.hpp"
#include "common.hpp"
#include "duet/body/body_model.hpp"
#include "duet/io/atomic_file.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/render/compositor.hpp"
#include "duet/vision/camera.hpp"
#include "duet/vision/video_io.hpp"

namespace duet::cli {
namespace {

namespace fs = std::filesystem;

// The library's defaults, so the command's are the same.
const CompositorOptions kDefaults;

std::string default_colour() {
  const cv::Vec3b& bgr = kDefaults.shading.colour;
  return fmt::format("{},{},{}", bgr[2], bgr[1], bgr[0]);
}

struct CompositeArgs {
  std::string video;
  std::string camera;
  std::string character;
  std::string person;
  std::string silhouettes;
  std::string out;
  std::string frames_dir;
  std::string light = default_light_text();
  std::string colour = default_colour();
  double shadow_opacity = kDefaults.shadow_opacity;
  double shadow_softness = kDefaults.shadow_softness_px;
  double ground = kDefaults.ground_height_mm;
  BodySizeFlags body_size;
  std::string person_unit;
  bool force = false;
  bool json = false;
  MotionReadFlags read;  // for the character; the person's file has its own unit
};

// The compositor's options the flags give (the light and colour only where they parse: the
// command checks their text, the library their values).
CompositorOptions to_options(const CompositeArgs& a) {
  CompositorOptions options;
  if (std::array<double, 3> light{}; parse_triple(a.light, light))
    options.shading.light_direction = Eigen::Vector3d(light[0], light[1], light[2]);
  if (std::array<double, 3> rgb{}; parse_triple(a.colour, rgb))
    options.shading.colour = cv::Vec3b(cv::saturate_cast<unsigned char>(rgb[2]),
                                       cv::saturate_cast<unsigned char>(rgb[1]),
                                       cv::saturate_cast<unsigned char>(rgb[0]));
  options.shadow_opacity = a.shadow_opacity;
  options.shadow_softness_px = a.shadow_softness;
  options.ground_height_mm = a.ground;
  return options;
}

void validate(const CompositeArgs& a, const CompositorOptions& options) {
  std::string problems;
  std::array<double, 3> values{};
  if (!parse_triple(a.light, values))
    problems += fmt::format("; --light wants x,y,z (towards the light), got '{}'", a.light);
  if (!parse_triple(a.colour, values) ||
      !std::all_of(values.begin(), values.end(), [](double c) { return c >= 0.0 && c <= 255.0; }))
    problems += fmt::format("; --colour wants R,G,B in 0..255, got '{}'", a.colour);
  for (const std::string& p : options.problems())
    problems += "; " + with_flag_names(p, {{"shadow opacity", "--shadow-opacity"},
                                           {"shadow softness", "--shadow-softness"},
                                           {"ground height", "--ground"},
                                           {"light direction", "--light"}});
  check_body_size_flags(a.body_size, problems);
  if (!a.silhouettes.empty() && a.person.empty())
    problems +=
        "; --silhouettes needs --person (the silhouette says where the person is, the tracked "
        "body how far away)";
  const fs::path out(a.out);
  if (!is_video_path(out)) {
    problems += fmt::format("; --out must be a video (.mp4, .avi, .mkv, .mov), got '{}'", a.out);
  } else if (fs::is_directory(out)) {
    problems += fmt::format("; --out '{}' is a folder", a.out);
  } else if (fs::exists(out) && !a.force) {
    problems += fmt::format("; --out '{}' exists (--force replaces it)", a.out);
  }
  if (!a.frames_dir.empty()) {
    const fs::path dir(a.frames_dir);
    if (fs::exists(dir) && !fs::is_directory(dir))
      problems += fmt::format("; --frames-dir '{}' exists and is not a folder", a.frames_dir);
    else if (fs::is_directory(dir) && !fs::is_empty(dir) && !a.force)
      problems +=
          fmt::format("; --frames-dir '{}' is not empty (--force replaces it)", a.frames_dir);
  }
  if (!problems.empty()) throw InvalidArgument("composite: " + problems.substr(2));
}

// The 20 body vertices of a motion file, at the video's rate.
MotionClip read_vertices(const std::string& path, const MotionReadFlags& flags, double fps,
                         const char* role) {
  MotionClip clip = read_motion_reporting(path, flags).clip;
  if (clip.frames() == 0)
    throw InvalidArgument(fmt::format("composite: the {} motion {} holds no frames", role, path));
  const auto mapping = find_vertex_mapping(clip.point_names);
  if (!mapping)
    throw InvalidArgument(fmt::format(
        "composite: no built-in body mapping fits the point names of {} ({}; expected the 20 "
        "body vertices of `duet track`/`duet respond`, CMU BVH/ASF or hhi names)",
        path, role));
  MotionClip vertices = body_vertices(clip, *mapping);
  if (std::abs(vertices.fps - fps) > 1e-6 * fps) {
    warn(fmt::format("the {} motion {} is at {} fps; resampled to the video's {} fps", role, path,
                     vertices.fps, fps));
    vertices = resample(vertices, fps);
  }
  return vertices;
}

// Where the silhouettes are: the folder, its silhouettes/ subfolder (duet synth), or a video.
fs::path silhouette_source(const std::string& given) {
  const fs::path path(given);
  if (fs::is_directory(path) && list_images(path).empty() && fs::is_directory(path / "silhouettes"))
    return path / "silhouettes";
  return path;
}

void run(const CompositeArgs& a) {
  const CompositorOptions options = to_options(a);
  validate(a, options);
  const Camera camera = fs::path(a.camera).extension() == ".xml" ? import_tsai_camera(a.camera)
                                                                 : read_camera(a.camera);
  duet::validate(camera, fmt::format("camera {}", a.camera));
  const Compositor compositor(camera, options);

  FrameSource video(a.video);
  const cv::Size size(camera.width, camera.height);
  if (video.size() != size)
    throw DimensionError(fmt::format("composite: frames of {} (width) against the camera's {}×{}",
                                     a.video, camera.width, camera.height),
                         camera.width, video.size().width);
  const double fps = video.fps() > 0.0 ? video.fps() : 30.0;

  const MotionClip character = read_vertices(a.character, a.read, fps, "character");
  std::optional<MotionClip> person;
  if (!a.person.empty()) {
    // --unit and the other motion flags describe the character's file (often a BVH of another
    // unit); the tracked person is usually `duet track`'s pose CSV in mm.
    MotionReadFlags person_flags;
    person_flags.unit = a.person_unit;
    person_flags.lenient = a.read.lenient;
    person = read_vertices(a.person, person_flags, fps, "person");
  }
  std::optional<FrameSource> silhouettes;
  long silhouette_frames = -1;
  if (!a.silhouettes.empty()) {
    silhouettes.emplace(silhouette_source(a.silhouettes));
    if (silhouettes->size() != size)
      throw DimensionError(
          fmt::format("composite: silhouettes in {} (width) against the camera's {}×{}",
                      a.silhouettes, camera.width, camera.height),
          camera.width, silhouettes->size().width);
    silhouette_frames = silhouettes->frame_count();
  }
  const BodySize body = body_size_from(a.body_size);

  // What bounds the number of frames: every input, the shortest wins.
  struct Limit {
    std::string what;
    long frames;
  };
  std::vector<Limit> limits = {{"character " + a.character, static_cast<long>(character.frames())}};
  if (person) limits.push_back({"person " + a.person, static_cast<long>(person->frames())});
  if (silhouette_frames >= 0) limits.push_back({"silhouettes " + a.silhouettes, silhouette_frames});
  long motion_limit = std::numeric_limits<long>::max();
  for (const auto& limit : limits) motion_limit = std::min(motion_limit, limit.frames);
  const long video_frames = video.frame_count();
  const long expected = video_frames >= 0 ? std::min(video_frames, motion_limit) : motion_limit;

  const auto output = open_video(a.out, fps, size);
  std::unique_ptr<AtomicOutputPath> frames_dir;
  if (!a.frames_dir.empty()) {
    frames_dir = std::make_unique<AtomicOutputPath>(fs::path(a.frames_dir));
    fs::create_directories(frames_dir->temporary());
  }

  CompositeLayers layers;
  std::vector<TruncatedCone> character_cones, person_cones;
  cv::Mat frame, mask_frame, mask;
  long frames = 0;
  double composite_seconds = 0.0;
  double occluded_fraction = 0.0, character_fraction = 0.0;
  bool video_ended = false, silhouettes_ended = false;
  ProgressBar progress("composite", expected);
  while (frames < motion_limit) {
    if (!video.read(frame)) {
      video_ended = true;
      break;
    }
    const auto index = static_cast<Eigen::Index>(frames);
    body_cones(body_vertex_matrix(character, index), body, character_cones);
    person_cones.clear();
    if (person) body_cones(body_vertex_matrix(*person, index), body, person_cones);
    mask.release();
    if (silhouettes) {
      if (!silhouettes->read(mask_frame)) {  // a video's frame count may be approximate
        silhouettes_ended = true;
        break;
      }
      cv::cvtColor(mask_frame, mask, cv::COLOR_BGR2GRAY);
    }
    const auto start = std::chrono::steady_clock::now();
    compositor.composite(frame, character_cones, person_cones, mask, layers);
    composite_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    character_fraction += static_cast<double>(cv::countNonZero(layers.character.mask)) /
                          static_cast<double>(layers.image.total());
    occluded_fraction += static_cast<double>(cv::countNonZero(layers.occluded)) /
                         static_cast<double>(layers.image.total());
    output->write(layers.image);
    if (frames_dir) {
      const fs::path file = frames_dir->temporary() / fmt::format("frame_{:06d}.png", frames);
      if (!cv::imwrite(file.string(), layers.image))
        throw IoError(fmt::format("composite: cannot write {}", file.string()));
    }
    ++frames;
    progress.update(frames);
  }
  progress.finish();
  if (frames == 0) throw InvalidArgument(fmt::format("composite: {} holds no frames", a.video));

  // Say which input ran out first when it was not the video.
  std::string limited_by = "video " + a.video;
  if (!video_ended && video_frames != frames) {
    if (silhouettes_ended) limited_by = "silhouettes " + a.silhouettes;
    for (const auto& limit : limits)
      if (!silhouettes_ended && limit.frames == frames) {
        limited_by = limit.what;
        break;
      }
    bool video_has_more = video_frames < 0 || video_frames > frames;
    if (video_frames < 0) video_has_more = video.read(frame);
    if (video_has_more)
      warn(fmt::format("the {} has {} frames at {} fps, fewer than the video; stopped after {}",
                       limited_by, frames, fps, frames));
  } else {
    for (const auto& limit : limits)
      if (limit.frames > frames)
        warn(fmt::format("the video {} ended after {} frames; the {} has {}", a.video, frames,
                         limit.what, limit.frames));
  }

  if (frames_dir) {
    // A folder cannot be renamed over a non-empty one: the old one goes once the new is whole.
    if (fs::is_directory(a.frames_dir)) fs::remove_all(a.frames_dir);
    frames_dir->commit();
  }
  output->commit();
  const std::string written = output->path().string();
  fmt::print(stderr, "composite: {} frames to {} ({}, {})\n", frames, written, output->codec_name(),
             output->fourcc());
  if (a.json) {
    const double n = static_cast<double>(frames);
    print_json(
        {{"frames", frames},
         {"fps", fps},
         {"width", camera.width},
         {"height", camera.height},
         {"out", written},
         {"codec", output->fourcc()},
         {"codec_name", output->codec_name()},
         {"frames_dir", a.frames_dir.empty() ? nlohmann::json() : nlohmann::json(a.frames_dir)},
         {"video_frames", video_frames},
         {"character_frames", character.frames()},
         {"person_frames", person ? nlohmann::json(person->frames()) : nlohmann::json()},
         {"limited_by", limited_by},
         {"light",
          {options.shading.light_direction.x(), options.shading.light_direction.y(),
           options.shading.light_direction.z()}},
         {"shadow_opacity", a.shadow_opacity},
         {"shadow_softness_px", a.shadow_softness},
         {"ground_mm", a.ground},
         {"body_height_mm", body.height_mm},
         {"mean_character_fraction", character_fraction / n},
         {"mean_occluded_fraction", occluded_fraction / n},
         {"composite_ms_per_frame", 1000.0 * composite_seconds / n}});
  }
}

void setup(CLI::App& root) {
  auto a = std::make_shared<CompositeArgs>();
  auto* command = root.add_subcommand(
      "composite",
      "Draw the character into the footage: shaded body model, ground shadow, occlusion by the "
      "tracked person");
  command->add_option("--video", a->video, "the footage (video file or folder of frames)")
      ->required();
  command
      ->add_option("--camera", a->camera,
                   "camera file (JSON) of the footage, or a Tsai calibration (.xml, as PETS 2009)")
      ->required();
  command
      ->add_option("--character", a->character,
                   "the character's motion B (pose CSV of the body vertices, as duet respond "
                   "writes, or any clip with a built-in body mapping), world mm")
      ->required();
  command->add_option("--person", a->person,
                      "the tracked person's motion A (as duet track writes): their depth decides "
                      "where the real pixels stay in front");
  command->add_option("--person-unit", a->person_unit,
                      "length unit of --person where the file does not say (--unit, --skeleton "
                      "and --columns apply to --character)");
  command->add_option("--silhouettes", a->silhouettes,
                      "the person's silhouettes (folder of white-on-black images in name order, "
                      "or a video); without, the tracked body's outline is the mask");
  command
      ->add_option("--out", a->out,
                   "output video (.mp4: H.264 where available, else mp4v; else MJPG in .avi)")
      ->required();
  command->add_option("--frames-dir", a->frames_dir,
                      "also write the composite frames as PNG (frame_NNNNNN.png) into this folder");
  command->add_option(
      "--light", a->light,
      fmt::format("direction towards the light, world x,y,z (Y up; default {})", a->light));
  command->add_option(
      "--colour", a->colour,
      fmt::format("the character's colour R,G,B before shading (default {})", a->colour));
  command->add_option("--shadow-opacity", a->shadow_opacity,
                      fmt::format("darkening at the shadow's centre, 0..1 (default {}; 0: no "
                                  "shadow)",
                                  a->shadow_opacity));
  command->add_option(
      "--shadow-softness", a->shadow_softness,
      fmt::format("blur of the shadow's edge, Gaussian sigma in px, ≥ 0 (default {})",
                  a->shadow_softness));
  command->add_option("--ground", a->ground,
                      fmt::format("height of the ground plane, mm (default {})", a->ground));
  add_body_size_flags(command, a->body_size);
  command->add_flag("--force", a->force, "replace an existing output video / frames folder");
  command->add_flag("--json", a->json, "print a JSON summary on standard output");
  add_motion_read_flags(command, a->read);
  command->callback([a] { run(*a); });
}

}  // namespace

DUET_REGISTER_COMMAND(60, composite, setup);

}  // namespace duet::cli
