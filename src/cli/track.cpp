// `duet track (--video V | --frames DIR | --silhouettes DIR) --camera cam.json --model HMM
// --out A_FILE …`: follows one person's 3D pose through single-camera footage with the annealed
// particle filter and the HMM prior (SPEC §5, issue #5).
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

#include <chrono>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/atomic_file.hpp"
#include "duet/io/body_model.hpp"
#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/track/automatic_start.hpp"
#include "duet/track/body_tracker.hpp"
#include "duet/track/follow_region.hpp"
#include "duet/vision/background.hpp"
#include "duet/vision/camera.hpp"
#include "duet/vision/video_io.hpp"
#include "tracker_flags.hpp"

namespace duet::cli {
namespace {

namespace fs = std::filesystem;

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
  std::string method = "horprasert";
  std::string edges = "frame";
  int median_frames = 50;
  double fps = 30.0;
  bool fps_given = false;  // --fps on the command line: it overrides a video's header
  long start_frame = 0;
  long max_frames = 0;
  std::string out;
  std::string overlay;
  bool json = false;
};

void validate(const TrackArgs& a) {
  std::string problems;
  const int sources = !a.video.empty() + !a.frames.empty() + !a.silhouettes.empty();
  if (sources != 1) problems += "; give exactly one of --video, --frames, --silhouettes";
  check_tracker_flags(a.tracker, problems);
  if (!(a.fps > 0.0) || !std::isfinite(a.fps))
    problems += fmt::format("; --fps must be positive, got {}", a.fps);
  if (a.start_frame < 0)
    problems += fmt::format("; --start-frame must be ≥ 0, got {}", a.start_frame);
  if (a.max_frames < 0) problems += fmt::format("; --max-frames must be ≥ 0, got {}", a.max_frames);
  if (a.median_frames < 1)
    problems += fmt::format("; --median-frames must be ≥ 1, got {}", a.median_frames);
  std::vector<double> v;
  if (a.follow != -1.0 && !(a.follow >= 0.0 && a.follow <= 10.0))
    problems += fmt::format("; --follow wants a margin in [0, 10], got {}", a.follow);
  if (!a.roi.empty() && (!parse_number_list(a.roi, 4, v) || v[2] <= 0 || v[3] <= 0))
    problems += fmt::format("; --roi wants x,y,w,h in pixels (w, h > 0), got '{}'", a.roi);
  if (!a.init.empty() && !parse_number_list(a.init, 3, v))
    problems += fmt::format("; --init wants x,z,heading (mm, mm, degrees), got '{}'", a.init);
  if (a.method != "horprasert" && a.method != "mog2")
    problems += fmt::format("; --method is horprasert or mog2, got '{}'", a.method);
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

// Silhouettes from background subtraction, or read from white-on-black images.
class SilhouetteMaker {
 public:
  explicit SilhouetteMaker(const TrackArgs& a) {
    if (!a.silhouettes.empty()) return;
    if (a.method == "horprasert") {
      model_ = std::make_unique<HorprasertBackground>();
    } else {
      model_ = std::make_unique<Mog2Background>();
    }
    const std::string& footage = a.video.empty() ? a.frames : a.video;
    if (a.background == "median") {
      model_->train(sample_frames(footage, a.median_frames), TrainingFrames::with_foreground);
    } else {
      model_->train(sample_frames(a.background, 200), TrainingFrames::background_only);
    }
  }
  void make(const cv::Mat& frame, cv::Mat& mask) {
    if (model_ == nullptr) {
      cv::cvtColor(frame, grey_, cv::COLOR_BGR2GRAY);
      cv::threshold(grey_, mask, 127, 255, cv::THRESH_BINARY);
    } else {
      model_->silhouette(frame, mask);
    }
  }

 private:
  std::unique_ptr<BackgroundSubtractor> model_;
  cv::Mat grey_;
};

// The estimated body over a frame: the silhouette tinted (alpha 0.45) and outlined.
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
  validate(a);
  // A Tsai XML calibration (the PETS 2009 files) is imported; anything else is a camera file.
  const Camera camera = fs::path(a.camera).extension() == ".xml" ? import_tsai_camera(a.camera)
                                                                 : read_camera(a.camera);
  duet::validate(camera, fmt::format("camera {}", a.camera));
  MotionModel model = load_motion_model(a.model);
  const std::string& input = !a.video.empty()    ? a.video
                             : !a.frames.empty() ? a.frames
                                                 : a.silhouettes;
  FrameSource source(input);  // fails early, before training, on an unreadable input
  source.folder_fps = a.fps;
  // The footage's rate: --fps when given (a video header can be wrong: vtest.avi's says 10 for
  // footage shot at 7), else the video's own, else the folder default.
  const double rate = a.fps_given || source.fps() <= 0.0 ? a.fps : source.fps();
  if (source.size() != cv::Size(camera.width, camera.height)) {
    throw DimensionError(fmt::format("frames of {} against the camera's {}×{} (width)", input,
                                     camera.width, camera.height),
                         camera.width, source.size().width);
  }

  BodyTrackerOptions options = a.tracker.to_options();
  BodyTracker tracker(camera, std::move(model), options);
  const BodyRenderer renderer(camera);
  SilhouetteMaker silhouettes(a);

  cv::Rect roi;
  std::vector<double> v;
  if (!a.roi.empty()) {
    parse_number_list(a.roi, 4, v);
    roi = cv::Rect(static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]),
                   static_cast<int>(v[3])) &
          cv::Rect(0, 0, camera.width, camera.height);
    if (roi.area() == 0)
      throw InvalidArgument(fmt::format("track: --roi {} lies outside the image", a.roi));
  }

  cv::Mat frame, mask, canvas;
  for (long skipped = 0; skipped < a.start_frame; ++skipped) {
    if (!source.read(frame)) {
      throw InvalidArgument(fmt::format("track: --start-frame {} is past the end of {} ({} frames)",
                                        a.start_frame, input, skipped));
    }
  }

  std::unique_ptr<AtomicOutputPath> overlay_path;
  cv::VideoWriter overlay;
  if (!a.overlay.empty()) {
    overlay_path = std::make_unique<AtomicOutputPath>(a.overlay);
    const bool avi = fs::path(a.overlay).extension() == ".avi";
    const int fourcc = avi ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                           : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
    if (!overlay.open(overlay_path->temporary().string(), fourcc, rate,
                      cv::Size(camera.width, camera.height), true)) {
      throw IoError(fmt::format("track: cannot open a video writer for {}", a.overlay));
    }
  }

  const long available =
      source.frame_count() < 0 ? -1 : std::max<long>(0, source.frame_count() - a.start_frame);
  const long total =
      a.max_frames > 0 && (available < 0 || a.max_frames < available) ? a.max_frames : available;
  std::vector<Eigen::VectorXd> poses;
  std::vector<BodyVertexMatrix> vertices;
  long evaluations = 0;
  double tracking_seconds = 0.0;
  std::vector<TruncatedCone> cones;
  BodySize size;
  ProgressBar progress("track", total);
  const auto loop_start = std::chrono::steady_clock::now();
  const bool frame_edges = a.edges == "frame" && a.silhouettes.empty();
  // Without --init the start needs the first frames' silhouettes (the direction of motion):
  // they are held back until the start is found, then tracked in order.
  const AutomaticStartOptions start_options;
  const std::size_t start_window =
      a.init.empty() ? static_cast<std::size_t>(std::ceil(start_options.window_s * rate - 1e-9)) + 1
                     : 1;
  std::vector<cv::Mat> held_frames;
  std::vector<TrackingObservation> held;
  bool started = false;
  nlohmann::json start_json;
  const auto track_one = [&](const cv::Mat& image, const TrackingObservation& observation) {
    const auto start = std::chrono::steady_clock::now();
    const TrackedFrame tracked = tracker.track(observation);
    tracking_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    evaluations += tracked.report.evaluations;
    poses.push_back(tracked.pose_mm);
    vertices.push_back(tracked.vertices_mm);
    if (a.follow >= 0.0 && started) {
      body_cones(tracked.vertices_mm, tracker.scaled_body_size(tracked.state.scale, size), cones);
      roi = follow_region(renderer, cones, a.follow);
    }
    if (overlay.isOpened()) {
      canvas = image.clone();
      body_cones(tracked.vertices_mm, tracker.scaled_body_size(tracked.state.scale, size), cones);
      draw_overlay(renderer, cones, roi, canvas);
      overlay.write(canvas);
    }
    progress.update(static_cast<long>(poses.size()));
  };
  const auto start_and_track_held = [&] {
    if (!a.init.empty()) {
      parse_number_list(a.init, 3, v);
      BodyState start = tracker.state_from_silhouette(held.front());
      start.x_mm = v[0];
      start.z_mm = v[1];
      start.heading_rad = v[2] * std::numbers::pi / 180.0;
      tracker.initialise(start);
    } else {
      const AutomaticStart found = automatic_start(tracker, held, rate, start_options);
      tracker.initialise(found.state);
      start_json = {{"x_mm", found.state.x_mm},
                    {"z_mm", found.state.z_mm},
                    {"heading_deg", found.state.heading_rad * 180.0 / std::numbers::pi},
                    {"heading_from_motion", found.heading_from_motion},
                    {"scale", found.state.scale},
                    {"speed_mm_s", found.speed_mm_s},
                    {"frames_used", found.frames_used}};
    }
    // The region moves only from the last held frame on: the held frames were cut with the
    // first region.
    for (std::size_t i = 0; i < held.size(); ++i) {
      started = i + 1 == held.size();
      track_one(held_frames[i], held[i]);
    }
    held.clear();
    held_frames.clear();
  };
  while ((a.max_frames == 0 || static_cast<long>(poses.size() + held.size()) < a.max_frames) &&
         source.read(frame)) {
    silhouettes.make(frame, mask);
    if (roi.area() > 0) mask = keep_region(mask, roi);
    TrackingObservation observation = make_observation(frame_edges ? frame : cv::Mat(), mask);
    if (started) {
      track_one(frame, observation);
      continue;
    }
    held_frames.push_back(overlay.isOpened() ? frame.clone() : cv::Mat());
    held.push_back(std::move(observation));
    if (held.size() >= start_window) start_and_track_held();
  }
  if (!started && !held.empty()) start_and_track_held();
  progress.finish();
  const double loop_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
  if (poses.empty() && a.start_frame > 0) {
    throw InvalidArgument(fmt::format("track: --start-frame {} is past the end of {} ({} frames)",
                                      a.start_frame, input, a.start_frame));
  }
  if (poses.empty()) throw InvalidArgument(fmt::format("track: {} holds no frames", input));

  MotionClip vertex_clip;
  for (const auto& name : body_vertex_names()) vertex_clip.point_names.emplace_back(name);
  vertex_clip.fps = rate;
  vertex_clip.positions_mm.resize(static_cast<Eigen::Index>(poses.size()), 3 * kBodyVertexCount);
  MotionClip point_clip;
  point_clip.point_names = tracker.model().points;
  point_clip.fps = rate;
  point_clip.positions_mm.resize(static_cast<Eigen::Index>(poses.size()), poses.front().size());
  for (std::size_t f = 0; f < poses.size(); ++f) {
    const auto row = static_cast<Eigen::Index>(f);
    vertex_clip.positions_mm.row(row) =
        Eigen::Map<const Eigen::RowVectorXd>(vertices[f].data(), 3 * kBodyVertexCount);
    point_clip.positions_mm.row(row) = poses[f].transpose();
  }
  write_pose_csv(points_path(a.out), point_clip);
  write_pose_csv(a.out, vertex_clip);
  if (overlay.isOpened()) {
    overlay.release();
    overlay_path->commit();
  }
  if (a.json) {
    const double frames = static_cast<double>(poses.size());
    print_json(
        {{"frames", poses.size()},
         {"fps", loop_seconds > 0.0 ? frames / loop_seconds : 0.0},
         {"tracking_fps", tracking_seconds > 0.0 ? frames / tracking_seconds : 0.0},
         {"evaluations_per_s", tracking_seconds > 0.0 ? evaluations / tracking_seconds : 0.0},
         {"evaluations", evaluations},
         {"layers", a.tracker.layers},
         {"particles", a.tracker.particles},
         {"start_frame", a.start_frame},
         {"footage_fps", rate},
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
