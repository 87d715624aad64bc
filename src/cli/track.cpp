// `duet track (--video V | --frames DIR | --silhouettes DIR) --camera cam.json --model HMM
// --out A_FILE …`: follows one person's 3D pose through single-camera footage with the annealed
// particle filter and the HMM prior (thesis ch. 5): the flags as FootageTrackingOptions, one
// track_footage call (pipeline/footage_tracking.hpp), the overlay drawn from its callback.
//
// Outputs: A_FILE is pose CSV of the 20 body vertices (body_vertex_names(), NaN where the
// model's mapping lacks one); beside it, A_FILE's stem + ".points.csv" holds the model's full
// point set in world mm (the pose vector the later stages read). Both are written only when
// every frame is tracked. Silhouettes: from a folder, white on black (> 127 is person); from a
// video or a folder of frames, by background subtraction (Horprasert by default, trained on a
// temporal median of frames spread over the footage unless --background names background-only
// footage). --roi keeps the silhouette inside one rectangle (one pedestrian); --follow moves that
// rectangle with the estimate from frame to frame (follow_region.hpp). Without --init the start
// is found from the first frames (automatic_start.hpp: the foot point on the floor, the heading
// from the direction of motion); --start-frame K starts at frame K of the footage, --fps
// overrides a video header's rate.
#include <fmt/format.h>

#include <cctype>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <string_view>
#include <utility>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/pipeline/footage_tracking.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/vision/camera.hpp"
#include "tracker_flags.hpp"

namespace duet::cli {
namespace {

namespace fs = std::filesystem;

// The library's defaults, so the command's are the same.
const FootageTrackingOptions kDefaults;

struct TrackArgs {
  std::string video;
  std::string frames;
  std::string silhouettes;
  std::string camera;
  std::string model;
  TrackerFlags tracker;
  std::string roi;
  double follow = -1.0;  // < 0: off
  std::string init;
  std::string background = "median";
  std::string method = kDefaults.background_model.method;
  std::string edges = "frame";
  int median_frames = kDefaults.background_model.median_frames;
  double fps = kDefaults.fps;
  bool fps_given = false;  // --fps on the command line: it overrides a video's header
  long start_frame = 0;
  long max_frames = 0;
  std::string out;
  std::string overlay;
  bool json = false;
};

// The library's option names as the flags that set them (the session's tracker settings are
// checked with their flags by check_tracker_flags).
std::string with_flag_names(std::string message) {
  static const std::pair<std::string_view, std::string_view> kFlags[] = {
      {"session: follow_margin", "--follow"},
      {"session: region", "--roi"},
      {"session: start", "--init"},
      {"start_frame", "--start-frame"},
      {"max_frames", "--max-frames"},
      {"background_model: median_frames", "--median-frames"},
      {"background_model: method", "--method"},
      {"fps", "--fps"}};
  const auto word = [&](std::size_t i) {
    const auto c = static_cast<unsigned char>(message[i]);
    return std::isalnum(c) || c == '_' || c == '-';
  };
  for (const auto& [field, flag] : kFlags) {
    std::size_t at = 0;
    while ((at = message.find(field, at)) != std::string::npos) {
      const std::size_t end = at + field.size();
      if ((at > 0 && word(at - 1)) || (end < message.size() && word(end))) {
        at = end;
        continue;
      }
      message.replace(at, field.size(), flag);
      at += flag.size();
    }
  }
  return message;
}

// The options the flags give; --roi and --init only when they parse (validate says when not).
FootageTrackingOptions to_options(const TrackArgs& a) {
  FootageTrackingOptions o;
  o.footage = !a.video.empty() ? a.video : !a.frames.empty() ? a.frames : a.silhouettes;
  o.silhouettes = !a.silhouettes.empty();
  o.background_model.method = a.method;
  if (a.background != "median") o.background_model.background = a.background;
  o.background_model.median_frames = a.median_frames;
  o.fps = a.fps;
  o.fps_overrides_video = a.fps_given;
  o.start_frame = a.start_frame;
  o.max_frames = a.max_frames;
  o.session.tracker = a.tracker.to_options();
  o.session.edges_from_frame = a.edges == "frame";
  if (a.follow != -1.0) o.session.follow_margin = a.follow;
  std::vector<double> v;
  if (!a.roi.empty() && parse_number_list(a.roi, 4, v))
    o.session.region = cv::Rect(static_cast<int>(v[0]), static_cast<int>(v[1]),
                                static_cast<int>(v[2]), static_cast<int>(v[3]));
  if (!a.init.empty() && parse_number_list(a.init, 3, v))
    o.session.start = GroundStart{v[0], v[1], v[2] * std::numbers::pi / 180.0, false};
  return o;
}

void validate(const TrackArgs& a, const FootageTrackingOptions& options) {
  std::string problems;
  const int sources = !a.video.empty() + !a.frames.empty() + !a.silhouettes.empty();
  if (sources != 1) problems += "; give exactly one of --video, --frames, --silhouettes";
  check_tracker_flags(a.tracker, problems);
  for (const std::string& p : options.problems())
    if (!p.starts_with("session: tracker:")) problems += "; " + with_flag_names(p);
  std::vector<double> v;
  if (!a.roi.empty() && (!parse_number_list(a.roi, 4, v) || v[2] <= 0 || v[3] <= 0))
    problems += fmt::format("; --roi wants x,y,w,h in pixels (w, h > 0), got '{}'", a.roi);
  if (!a.init.empty() && !parse_number_list(a.init, 3, v))
    problems += fmt::format("; --init wants x,z,heading (mm, mm, degrees), got '{}'", a.init);
  if (a.edges != "frame" && a.edges != "silhouette")
    problems += fmt::format("; --edges is frame or silhouette, got '{}'", a.edges);
  if (!a.overlay.empty() && !is_video_path(a.overlay))
    problems +=
        fmt::format("; --overlay must be a video (.avi, .mp4, .mkv, .mov), got '{}'", a.overlay);
  if (!a.out.empty() && fs::is_directory(a.out))
    problems += fmt::format("; --out '{}' is a folder; it names the pose CSV", a.out);
  if (!problems.empty()) throw InvalidArgument("track" + problems);
}

fs::path points_path(const fs::path& out) {
  return out.parent_path() / (out.stem().string() + ".points.csv");
}

// The estimated body over a frame: the silhouette tinted (alpha 0.45) and outlined, and the
// region the next frame's silhouette is kept in.
void draw_overlay(const BodyRenderer& renderer, const std::vector<TruncatedCone>& cones,
                  const cv::Rect& roi, cv::Mat& canvas) {
  const cv::Mat mask = renderer.silhouette(cones);
  cv::Mat tint(canvas.size(), canvas.type(), cv::Scalar(40, 220, 255));
  cv::Mat blended;
  cv::addWeighted(canvas, 0.55, tint, 0.45, 0.0, blended);
  blended.copyTo(canvas, mask);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(canvas, contours, -1, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  if (roi.area() > 0) cv::rectangle(canvas, roi, cv::Scalar(255, 160, 0), 1);
}

void run(const TrackArgs& a) {
  const FootageTrackingOptions options = to_options(a);
  validate(a, options);
  // A Tsai XML calibration (the PETS 2009 files) is imported; anything else is a camera file.
  const Camera camera = fs::path(a.camera).extension() == ".xml" ? import_tsai_camera(a.camera)
                                                                 : read_camera(a.camera);
  duet::validate(camera, fmt::format("camera {}", a.camera));
  MotionModel model = load_motion_model(a.model);

  const BodyRenderer renderer(camera);
  std::unique_ptr<VideoFileWriter> overlay;
  cv::Mat canvas;
  std::optional<ProgressBar> progress;
  const auto on_frame = [&](const SessionFrame& f, const FootageProgress& p) {
    if (!progress) progress.emplace("track", p.frames_expected);
    if (!a.overlay.empty()) {
      if (!overlay) overlay = open_video(a.overlay, p.fps, cv::Size(camera.width, camera.height));
      canvas = f.image.clone();
      draw_overlay(renderer, f.cones, f.next_region, canvas);
      overlay->write(canvas);
    }
    progress->update(p.frames_done);
  };
  FootageTrack track;
  try {
    track = track_footage(camera, std::move(model), options, on_frame);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(with_flag_names(e.what()));
  }
  if (progress) progress->finish();

  write_pose_csv(points_path(a.out), track.points);
  write_pose_csv(a.out, track.vertices);
  if (overlay) overlay->commit();
  if (a.json) {
    nlohmann::json start_json;
    if (const auto& found = track.automatic_start)
      start_json = {{"x_mm", found->state.x_mm},
                    {"z_mm", found->state.z_mm},
                    {"heading_deg", found->state.heading_rad * 180.0 / std::numbers::pi},
                    {"heading_from_motion", found->heading_from_motion},
                    {"scale", found->state.scale},
                    {"speed_mm_s", found->speed_mm_s},
                    {"frames_used", found->frames_used}};
    const double frames = static_cast<double>(track.points.frames());
    const double tracking_seconds = track.tracking_seconds;
    print_json(
        {{"frames", track.points.frames()},
         {"fps", track.loop_seconds > 0.0 ? frames / track.loop_seconds : 0.0},
         {"tracking_fps", tracking_seconds > 0.0 ? frames / tracking_seconds : 0.0},
         {"evaluations_per_s",
          tracking_seconds > 0.0 ? static_cast<double>(track.evaluations) / tracking_seconds : 0.0},
         {"evaluations", track.evaluations},
         {"layers", a.tracker.layers},
         {"particles", a.tracker.particles},
         {"start_frame", a.start_frame},
         {"footage_fps", track.fps},
         {"start", a.init.empty() ? start_json : nlohmann::json("--init")},
         {"out", a.out},
         {"points", points_path(a.out).string()}});
  }
}

void setup(CLI::App& root) {
  auto a = std::make_shared<TrackArgs>();
  auto* command = root.add_subcommand(
      "track",
      "Track one person's 3D pose in single-camera video (annealed particle filter + HMM prior)");
  command->add_option("--video", a->video, "video file; silhouettes by background subtraction");
  command->add_option("--frames", a->frames,
                      "folder of frames in name order; silhouettes by background subtraction");
  command->add_option("--silhouettes", a->silhouettes,
                      "folder of silhouettes (white on black) in name order");
  command
      ->add_option("--camera", a->camera,
                   "camera file (JSON) of the footage, or a Tsai calibration (.xml, as PETS 2009)")
      ->required();
  command->add_option("--model", a->model, "motion model (duet train hmm, body frame)")->required();
  command
      ->add_option("--out", a->out,
                   "pose CSV of the 20 body vertices; <stem>.points.csv beside it holds the "
                   "model's full point set")
      ->required();
  add_tracker_flags(command, a->tracker);
  command->add_option("--roi", a->roi, "x,y,w,h: keep the silhouette inside this rectangle (px)");
  command->add_option("--follow", a->follow,
                      "MARGIN: from the second frame on, keep the silhouette inside the last "
                      "estimate's outline grown by MARGIN × its size (e.g. 0.35; --roi is then the "
                      "first frame's region)");
  command->add_option("--init", a->init,
                      "x,z,heading: start at this ground position (mm) and heading (degrees; 0 "
                      "faces +Z) instead of finding them (the first silhouettes' foot point on the "
                      "floor, the heading from the direction of motion)");
  command->add_option("--background", a->background,
                      "background-only footage (video or folder), or 'median' (default): a "
                      "temporal median of the footage itself");
  command->add_option("--method", a->method,
                      "background subtraction: horprasert (default) or mog2");
  command->add_option("--median-frames", a->median_frames,
                      "frames spread over the footage for 'median' (default 50)");
  command->add_option("--edges", a->edges,
                      "edge map from the 'frame' (default) or the 'silhouette' boundary");
  auto* fps = command->add_option(
      "--fps", a->fps,
      "frame rate of the footage: a folder of images (default 30), or a video whose header is "
      "wrong (default: the header's)");
  command->add_option("--start-frame", a->start_frame,
                      "start tracking at this frame of the video or folder (0 = the first; the "
                      "outputs begin there)");
  command->add_option("--max-frames", a->max_frames, "stop after this many frames (0 = all)");
  command->add_option("--overlay", a->overlay,
                      "video of the frames with the estimated body drawn over them");
  command->add_flag("--json", a->json,
                    "print frames, fps (achieved) and evaluations_per_s as JSON");
  command->callback([a, fps] {
    a->fps_given = fps->count() > 0;
    run(*a);
  });
}

}  // namespace

DUET_REGISTER_COMMAND(54, track, setup);

}  // namespace duet::cli
