// `duet eval track --video V --camera CAM --truth GT.txt --model M`: every annotated person of a
// MOTChallenge gt file tracked from their first box over their stay (evaluate_video_tracking),
// a table per person on standard output (or --json), the per-frame rows in one CSV (--csv FILE:
// one file with a person column, so one read gives every person), an overlay video of every
// tracked person (--overlay FILE).
#include "eval_track_video.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "common.hpp"
#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"
#include "duet/io/mot_truth.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/pipeline/video_evaluation.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/vision/camera.hpp"
#include "duet/vision/video_io.hpp"

namespace duet::cli {
namespace {

namespace fs = std::filesystem;

const VideoEvaluationOptions kDefaults;

// The options the flags give (the persons only where their list parses).
VideoEvaluationOptions to_options(const VideoEvalFlags& f, const VideoEvalShared& s) {
  VideoEvaluationOptions o;
  o.tracking.footage = f.video;
  o.tracking.session.tracker = s.tracker.to_options();
  if (f.follow) o.tracking.session.follow_margin = *f.follow;
  if (f.fps) {
    o.tracking.fps = *f.fps;
    o.tracking.fps_overrides_video = true;
  }
  o.max_frames = s.frames;
  o.threads = s.tracker.threads;
  if (!f.persons.empty()) {
    std::vector<std::string> list_problems;
    o.persons = parse_integer_list(f.persons, "--persons", 0, list_problems);
  }
  return o;
}

void validate(const VideoEvalFlags& f, const VideoEvalShared& s,
              const VideoEvaluationOptions& options) {
  std::string problems;
  if (f.video.empty()) problems += "; --video is required with --truth";
  if (f.truth.empty()) problems += "; --truth is required with --video";
  if (s.camera.empty()) problems += "; --camera is required with --video";
  if (s.model.empty())
    problems +=
        "; --model is required: a motion model trained at the footage's rate, e.g. duet train "
        "hmm --input $DUET_DATA/cmu/{18_01,19_01,22_14,23_14}.bvh --unit cmu --frame body "
        "--states 12 --energy 0.97 --fps 7 --out model.json (scripts/eval-track-video.sh)";
  for (const std::string& flag : s.synthetic_flags_given)
    problems += fmt::format("; {} is for synthetic frames (--motion), not --video", flag);
  check_tracker_flags(s.tracker, problems);
  // The library checks the values; the tracker's and the footage's are named above.
  for (const std::string& p : options.problems()) {
    if (p.starts_with("tracking: session: tracker:") || p.starts_with("tracking: footage ") ||
        p.starts_with("threads "))
      continue;
    problems += "; " + with_flag_names(p, {{"tracking: session: follow_margin", "--follow"},
                                           {"tracking: fps", "--fps"},
                                           {"max_frames", "--frames"}});
  }
  if (!f.persons.empty()) {
    std::vector<std::string> list_problems;
    parse_integer_list(f.persons, "--persons", 0, list_problems);
    for (const std::string& p : list_problems) problems += "; " + p;
  }
  if (!f.overlay.empty() && !is_video_path(f.overlay))
    problems +=
        fmt::format("; --overlay must be a video (.avi, .mp4, .mkv, .mov), got '{}'", f.overlay);
  if (!f.csv.empty() && fs::is_directory(f.csv))
    problems += fmt::format("; --csv '{}' is a folder; it names the per-frame CSV", f.csv);
  if (!problems.empty()) throw InvalidArgument("eval track" + problems);
}

std::string number(double v, int decimals = 4) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : std::string();
}

void write_rows_csv(const fs::path& path, const VideoEvaluation& e) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "person,frame,time_s,scored,ground_error_m,iou,estimate_x,estimate_y,truth_x,truth_y,"
           "estimate_left,estimate_top,estimate_width,estimate_height,truth_left,truth_top,"
           "truth_width,truth_height\n";
    for (const PersonScore& p : e.persons)
      for (const ScoredFrame& f : p.frames) {
        const bool has_box = f.truth_box.area() > 0.0;
        out << fmt::format(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", p.id, f.frame,
            number(static_cast<double>(f.frame - 1) / e.fps), f.scored ? 1 : 0,
            number(f.ground_error_m), number(f.iou), number(f.estimate_ground.x()),
            number(f.estimate_ground.y()), number(f.truth_ground.x()), number(f.truth_ground.y()),
            f.estimate_box.x, f.estimate_box.y, f.estimate_box.width, f.estimate_box.height,
            has_box ? number(f.truth_box.x, 3) : "", has_box ? number(f.truth_box.y, 3) : "",
            has_box ? number(f.truth_box.width, 3) : "",
            has_box ? number(f.truth_box.height, 3) : "");
      }
  });
}

// A colour per person, from a fixed palette (BGR).
cv::Scalar colour_of(std::size_t person) {
  static const std::array<cv::Scalar, 8> kPalette = {
      cv::Scalar(40, 220, 255), cv::Scalar(255, 160, 0), cv::Scalar(80, 220, 80),
      cv::Scalar(200, 90, 255), cv::Scalar(60, 60, 255), cv::Scalar(255, 255, 80),
      cv::Scalar(0, 140, 255),  cv::Scalar(255, 90, 170)};
  return kPalette[person % kPalette.size()];
}

// Every tracked person over the video: the estimated body tinted and outlined in the person's
// colour, the annotated box in white, the person's id and the frame's ground error.
void write_overlay(const fs::path& path, const fs::path& video, const Camera& camera,
                   const VideoEvaluation& e) {
  long first = 0, last = 0;
  for (const PersonScore& p : e.persons) {
    first = first == 0 ? p.first_frame : std::min(first, p.first_frame);
    last = std::max(last, p.last_frame);
  }
  FrameSource source(video);
  const auto output = open_video(path, e.fps, cv::Size(camera.width, camera.height));
  const BodyRenderer renderer(camera);
  ProgressBar progress("overlay", last - first + 1);
  cv::Mat frame, mask, tint, blended;
  for (long at = 1; at <= last && source.read(frame); ++at) {
    if (at < first) continue;
    cv::Mat canvas = frame.clone();
    for (std::size_t i = 0; i < e.persons.size(); ++i) {
      const PersonScore& p = e.persons[i];
      if (at < p.first_frame || at > p.last_frame) continue;
      const ScoredFrame& f = p.frames[static_cast<std::size_t>(at - p.first_frame)];
      const cv::Scalar colour = colour_of(i);
      renderer.silhouette(f.cones, mask);
      tint = cv::Mat(canvas.size(), canvas.type(), colour);
      cv::addWeighted(canvas, 0.55, tint, 0.45, 0.0, blended);
      blended.copyTo(canvas, mask);
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      cv::drawContours(canvas, contours, -1, colour, 1, cv::LINE_AA);
      if (f.truth_box.area() > 0.0)
        cv::rectangle(canvas, cv::Rect(f.truth_box), cv::Scalar(255, 255, 255), 1);
      const std::string label =
          f.scored ? fmt::format("{} {:.2f} m", p.id, f.ground_error_m) : fmt::format("{}", p.id);
      const cv::Point at_label(
          static_cast<int>(f.estimate_box.area() > 0.0 ? f.estimate_box.x : f.truth_box.x),
          std::max(
              12, static_cast<int>(f.estimate_box.area() > 0.0 ? f.estimate_box.y : f.truth_box.y) -
                      4));
      cv::putText(canvas, label, at_label, cv::FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv::LINE_AA);
    }
    cv::putText(canvas, fmt::format("frame {}", at), cv::Point(8, camera.height - 8),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    output->write(canvas);
    progress.update(at - first + 1);
  }
  progress.finish();
  output->commit();
}

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

void print_table(const VideoEvaluation& e, const VideoEvaluationOptions& o) {
  fmt::print("{:>6} {:>6} {:>8} {:>8} {:>8} {:>6} {:>7} {:>6} {:>5}\n", "person", "frames",
             "mean m", "median m", "max m", "@frame", "> 1.5 m", "IoU", "lost");
  for (const PersonScore& p : e.persons)
    fmt::print("{:>6} {:>6} {:>8.3f} {:>8.3f} {:>8.3f} {:>6} {:>7} {:>6.3f} {:>5}\n", p.id,
               p.scored_frames, p.mean_ground_error_m, p.median_ground_error_m,
               p.max_ground_error_m, p.worst_frame, p.frames_off, p.mean_iou,
               p.lost ? "yes" : "no");
  fmt::print("{:>6} {:>6} {:>8.3f} {:>8.3f} {:>8.3f} {:>6} {:>7} {:>6.3f} {:>5}\n", "all",
             e.scored_frames, e.mean_ground_error_m, e.median_ground_error_m, e.max_ground_error_m,
             "", e.frames_off, e.mean_iou, "");
  fmt::print(
      "mean of the persons' means {:.3f} m; {} fps ({}); follow {}, region {:.0f} % over "
      "the first box; {} layers x {} particles, seed {}\n",
      e.mean_of_person_means_m, e.fps, e.fps_source,
      o.tracking.session.follow_margin.value_or(-1.0), 100.0 * (1.0 + o.roi_growth),
      o.tracking.session.tracker.annealing.layers, o.tracking.session.tracker.annealing.particles,
      o.tracking.session.tracker.annealing.seed);
}

nlohmann::json to_json(const VideoEvaluation& e, const VideoEvaluationOptions& o,
                       const VideoEvalFlags& f) {
  nlohmann::json persons = nlohmann::json::array();
  for (const PersonScore& p : e.persons) {
    nlohmann::json start;
    if (p.start)
      start = {{"x_mm", p.start->state.x_mm},
               {"z_mm", p.start->state.z_mm},
               {"heading_deg", p.start->state.heading_rad * 180.0 / std::numbers::pi},
               {"heading_from_motion", p.start->heading_from_motion},
               {"scale", p.start->state.scale}};
    persons.push_back(
        {{"id", p.id},
         {"first_frame", p.first_frame},
         {"last_frame", p.last_frame},
         {"frames", p.scored_frames},
         {"mean_ground_error_m", finite_or_null(p.mean_ground_error_m)},
         {"median_ground_error_m", finite_or_null(p.median_ground_error_m)},
         {"max_ground_error_m", finite_or_null(p.max_ground_error_m)},
         {"worst_frame", p.worst_frame},
         {"frames_off", p.frames_off},
         {"mean_iou", finite_or_null(p.mean_iou)},
         {"lost", p.lost},
         {"start", start},
         {"tracking_fps", p.tracking_seconds > 0.0
                              ? static_cast<double>(p.frames.size()) / p.tracking_seconds
                              : 0.0}});
  }
  return {{"persons", persons},
          {"frames", e.scored_frames},
          {"mean_ground_error_m", finite_or_null(e.mean_ground_error_m)},
          {"median_ground_error_m", finite_or_null(e.median_ground_error_m)},
          {"max_ground_error_m", finite_or_null(e.max_ground_error_m)},
          {"mean_iou", finite_or_null(e.mean_iou)},
          {"frames_off", e.frames_off},
          {"mean_of_person_means_m", finite_or_null(e.mean_of_person_means_m)},
          {"off_error_m", o.off_error_m},
          {"fps", e.fps},
          {"fps_source", e.fps_source},
          {"follow", o.tracking.session.follow_margin.value_or(-1.0)},
          {"roi_growth", o.roi_growth},
          {"layers", o.tracking.session.tracker.annealing.layers},
          {"particles", o.tracking.session.tracker.annealing.particles},
          {"seed", o.tracking.session.tracker.annealing.seed},
          {"csv", f.csv},
          {"overlay", f.overlay}};
}

}  // namespace

void add_video_eval_flags(CLI::App* command, VideoEvalFlags& flags) {
  command->add_option("--video", flags.video,
                      "real video: track the annotated people of --truth in it (with --camera, "
                      "--model) instead of synthetic frames");
  command->add_option("--truth", flags.truth,
                      "MOTChallenge gt.txt of --video (frame,id,box,flag,x,y,z; x, y metres in "
                      "the calibration's world); a seqinfo.ini beside it gives the frame rate");
  command->add_option_function<double>(
      "--fps", [&flags](const double& fps) { flags.fps = fps; },
      "frame rate of --video (default: seqinfo.ini's frameRate beside --truth, else the video "
      "header's)");
  command->add_option("--persons", flags.persons,
                      "ids of --truth to track, e.g. 2,9 (default: every person)");
  command->add_option_function<double>(
      "--follow", [&flags](const double& margin) { flags.follow = margin; },
      fmt::format("margin of the region that follows each person (default {})",
                  kDefaults.tracking.session.follow_margin.value_or(0.0)));
  command->add_option("--csv", flags.csv,
                      "with --video: one CSV of every person's frames (ground error, IoU, both "
                      "positions and boxes)");
  command->add_option("--overlay", flags.overlay,
                      "with --video: video of the footage with every tracked body and annotated "
                      "box drawn over it");
}

void run_video_eval(const VideoEvalFlags& f, const VideoEvalShared& s) {
  const VideoEvaluationOptions o = to_options(f, s);
  validate(f, s, o);

  const Camera camera = fs::path(s.camera).extension() == ".xml" ? import_tsai_camera(s.camera)
                                                                 : read_camera(s.camera);
  duet::validate(camera, fmt::format("camera {}", s.camera));
  const MotionModel model = load_motion_model(s.model);
  const MotTruth truth = read_mot_truth(f.truth);
  {
    const double rate = f.fps ? *f.fps : truth.fps ? *truth.fps : FrameSource(f.video).fps();
    if (rate > 0.0 && std::abs(model.fps - rate) > 0.01 * rate)
      warn(
          fmt::format("the model {} was trained at {} frames/s, the footage runs at {}: train "
                      "it with --fps {} for a prior that moves at the footage's pace",
                      s.model, model.fps, rate, rate));
  }

  std::optional<ProgressBar> progress;
  const VideoEvaluation e =
      evaluate_video_tracking(camera, model, truth, o, [&](const VideoEvaluationProgress& p) {
        if (!progress) progress.emplace("eval track", p.frames_total);
        progress->update(p.frames_done);
      });
  if (progress) progress->finish();
  if (!f.csv.empty()) write_rows_csv(f.csv, e);
  if (!f.overlay.empty()) write_overlay(f.overlay, f.video, camera, e);
  if (s.json) {
    print_json(to_json(e, o, f));
  } else {
    print_table(e, o);
  }
}

}  // namespace duet::cli
