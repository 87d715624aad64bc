// `duet eval track --motion FILE… --model HMM [--conditions standard|own] [--start auto|truth]
// …`: the tracker on synthetic frames of held-out motion (thesis
// §5.3.6, Figs. 5.8–5.10). Each motion is rendered, under every condition of the table
// (standard_tracking_conditions: bodies that are not the tracker's, several views, noise; the
// tracker's own body is one row), with exact ray-cast silhouettes and shaded frames, tracked
// from a start found in the first frames (automatic_start; --start truth: the state nearest the
// true first frame, the thesis's setting), and scored per frame by the mean 3D distance over the
// 20 body vertices (mm). --conditions own is the old single row: the tracker's body, --camera or
// default_evaluation_camera, --noise/--blur.
// With --video V --truth GT.txt it scores real video against annotated people instead
// (eval_track_video.cpp).
#include <fmt/format.h>

#include <numbers>
#include <optional>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/atomic_file.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/track/tracking_evaluation.hpp"
#include "duet/vision/camera.hpp"
#include "eval.hpp"
#include "eval_track_video.hpp"
#include "plot.hpp"
#include "tracker_flags.hpp"
#include "train.hpp"

namespace duet::cli {
namespace {

namespace fs = std::filesystem;

struct EvalTrackArgs {
  std::vector<std::string> motions;
  std::string camera;
  std::string model;
  TrackerFlags tracker;
  double noise = 0.0;
  double blur = 0.0;
  long frames = 0;
  std::optional<long> drop_first;  // at the model's rate; not given: an added rest pose is found
  bool keep_rest_pose = false;
  int image_width = 320;
  std::string plot;
  std::string conditions = "standard";
  std::string start = "auto";
  bool json = false;
  MotionReadFlags read;
  VideoEvalFlags video;  // --video --truth: real video (eval_track_video.hpp)
};

// The options every condition shares (a condition sets its own body and noise).
SyntheticTrackingOptions synthetic_options(const EvalTrackArgs& a) {
  SyntheticTrackingOptions o;
  o.noise_flip_probability = a.noise;
  o.noise_blur_sigma_px = a.blur;
  o.noise_seed = a.tracker.seed;
  o.max_frames = a.frames;
  o.start_from_truth = a.start == "truth";
  return o;
}

void validate(const EvalTrackArgs& a) {
  std::string problems;
  if (a.motions.empty())
    problems += "; give --motion FILE… (synthetic frames) or --video V --truth GT.txt (real video)";
  if (a.model.empty()) problems += "; --model is required";
  check_tracker_flags(a.tracker, problems);
  for (const std::string& p : synthetic_options(a).problems())
    problems += "; " + with_flag_names(p, {{"noise flip probability", "--noise"},
                                           {"noise blur sigma", "--blur"},
                                           {"max frames", "--frames"}});
  if (a.image_width < 4 || a.image_width > 4096 || a.image_width % 4 != 0)
    problems +=
        fmt::format("; --image-width must be a multiple of 4 in 4..4096, got {}", a.image_width);
  if (!a.camera.empty() && a.image_width != 320)
    problems += "; --image-width sets the default camera; give it or --camera, not both";
  if (a.drop_first && *a.drop_first < 0)
    problems += fmt::format("; --drop-first must be ≥ 0, got {}", *a.drop_first);
  if (a.drop_first && a.keep_rest_pose)
    problems += "; give --drop-first N or --keep-rest-pose, not both";
  if (a.conditions != "standard" && a.conditions != "own")
    problems += fmt::format("; --conditions is standard or own, got '{}'", a.conditions);
  if (a.start != "auto" && a.start != "truth")
    problems += fmt::format("; --start is auto or truth, got '{}'", a.start);
  if (a.conditions == "standard") {
    if (!a.camera.empty())
      problems += "; --camera needs --conditions own (the standard conditions set their views)";
    if (a.noise != 0.0 || a.blur != 0.0)
      problems +=
          "; --noise and --blur need --conditions own (the standard conditions set their noise)";
  }
  if (!a.plot.empty() && fs::exists(a.plot) && !fs::is_directory(a.plot))
    problems += fmt::format("; --plot '{}' exists and is not a folder", a.plot);
  if (!problems.empty()) throw InvalidArgument("eval track" + problems);
}

void write_error_csv(const fs::path& path, const TrackingEvaluation& e) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "frame,time_s,error_mm,floor_error_mm,root_error_mm,pose_error_mm,estimate_energy,"
           "floor_energy\n";
    for (Eigen::Index f = 0; f < e.error_mm.size(); ++f) {
      out << fmt::format("{},{},{},{},{},{},{},{}\n", f,
                         static_cast<double>(f) / e.truth_vertices.fps, e.error_mm[f],
                         e.floor_error_mm[f], e.root_error_mm[f], e.pose_error_mm[f],
                         e.estimate_energy[f], e.floor_energy[f]);
    }
  });
}

nlohmann::json body_json(const BodyVariation& b) {
  if (b.is_identity()) return "tracker's own";
  return {{"stature_mm", b.stature_mm},
          {"leg_scale", b.leg_scale},
          {"arm_scale", b.arm_scale},
          {"radius_scale", std::vector<double>(b.radius_scale.begin(), b.radius_scale.end())}};
}

Eigen::VectorXd concatenated(const std::vector<const Eigen::VectorXd*>& parts) {
  Eigen::Index size = 0;
  for (const auto* p : parts) size += p->size();
  Eigen::VectorXd all(size);
  Eigen::Index at = 0;
  for (const auto* p : parts) {
    all.segment(at, p->size()) = *p;
    at += p->size();
  }
  return all;
}

void run(const EvalTrackArgs& a) {
  validate(a);
  const MotionModel model = load_motion_model(a.model);
  std::optional<Camera> given_camera;
  if (!a.camera.empty()) given_camera = read_camera(a.camera);

  BodyTrackerOptions tracker = a.tracker.to_options();
  std::vector<TrackingCondition> conditions;
  if (a.conditions == "own") {
    TrackingCondition own;
    own.name = "own-body";
    own.own_body = true;
    own.noise_flip_probability = a.noise;
    conditions.push_back(own);
  } else {
    conditions = standard_tracking_conditions();
  }

  std::vector<std::pair<std::string, MotionClip>> clips;
  for (const auto& path : a.motions) {
    // --drop-first counts frames at the model's rate, dropped after resampling; without it an
    // added rest pose at the source's frame 0 is found and dropped.
    FirstFrameFlags source_first;
    source_first.keep_rest_pose = a.keep_rest_pose;
    if (a.drop_first) source_first.drop_first = 0;
    MotionClip clip = read_clip_for_model(path, a.read, model.fps, source_first);
    if (a.drop_first && *a.drop_first > 0) {
      if (*a.drop_first >= clip.frames())
        throw InvalidArgument(
            fmt::format("eval track: --drop-first {} leaves no frames of {}", *a.drop_first, path));
      clip = slice_frames(clip, *a.drop_first);
    }
    clips.emplace_back(path, clip_for_model_points(clip, model.points, path));
  }

  std::vector<TrackingEvaluation> results;  // condition-major
  nlohmann::json per_condition = nlohmann::json::array();
  for (const TrackingCondition& condition : conditions) {
    SyntheticTrackingOptions synthetic = synthetic_options(a);
    synthetic.noise_flip_probability = condition.noise_flip_probability;
    synthetic.noise_blur_sigma_px = a.conditions == "own" ? a.blur : 0.0;
    synthetic.body = condition.body();
    nlohmann::json per_motion = nlohmann::json::array();
    std::vector<const Eigen::VectorXd*> errors, floors, roots, poses;
    const std::size_t first_result = results.size();
    for (const auto& [path, ordered] : clips) {
      const Camera camera =
          given_camera ? *given_camera : evaluation_camera(ordered, condition.view, a.image_width);
      const long total =
          a.frames > 0 ? std::min<long>(a.frames, ordered.frames()) : ordered.frames();
      ProgressBar progress(
          fmt::format("eval track {} {}", condition.name, fs::path(path).filename().string()),
          total);
      results.push_back(evaluate_tracking(ordered, camera, model, tracker, synthetic,
                                          [&](long done, long) { progress.update(done); }));
      progress.finish();
      const TrackingEvaluation& e = results.back();
      if (!a.plot.empty()) {
        fs::create_directories(a.plot);
        const std::string stem = fs::path(path).stem().string() + "_" + condition.name;
        write_error_csv(fs::path(a.plot) / (stem + "_error.csv"), e);
        write_line_plot_png(fs::path(a.plot) / (stem + "_error.png"),
                            fmt::format("tracking error, {} ({} x {})", stem, a.tracker.layers,
                                        a.tracker.particles),
                            "frame", "mean vertex error (mm)", {PlotSeries{"error", e.error_mm}});
      }
      per_motion.push_back(
          {{"motion", path},
           {"frames", e.error_mm.size()},
           {"mean_error_mm", e.mean_error_mm},
           {"median_error_mm", e.median_error_mm},
           {"max_error_mm", e.error_mm.maxCoeff()},
           {"floor_error_mm", finite_mean(e.floor_error_mm)},
           {"root_error_mm", finite_mean(e.root_error_mm)},
           {"pose_error_mm", finite_mean(e.pose_error_mm)},
           {"estimate_energy", finite_mean(e.estimate_energy)},
           {"floor_energy", finite_mean(e.floor_energy)},
           {"frames_energy_prefers_estimate",
            (e.estimate_energy.array() < e.floor_energy.array()).count()},
           {"start",
            {{"x_mm", e.start.x_mm},
             {"z_mm", e.start.z_mm},
             {"heading_deg", e.start.heading_rad * 180.0 / std::numbers::pi},
             {"heading_from_motion", e.heading_from_motion},
             {"scale", e.start.scale}}},
           {"evaluations_per_s",
            e.seconds_tracking > 0.0 ? e.evaluations / e.seconds_tracking : 0.0},
           {"tracking_fps",
            e.seconds_tracking > 0.0 ? e.error_mm.size() / e.seconds_tracking : 0.0}});
    }
    for (std::size_t i = first_result; i < results.size(); ++i) {
      errors.push_back(&results[i].error_mm);
      floors.push_back(&results[i].floor_error_mm);
      roots.push_back(&results[i].root_error_mm);
      poses.push_back(&results[i].pose_error_mm);
    }
    const Eigen::VectorXd all = concatenated(errors);
    per_condition.push_back(
        {{"name", condition.name},
         {"body", body_json(synthetic.body)},
         {"body_seed",
          condition.own_body ? nlohmann::json(nullptr) : nlohmann::json(condition.body_seed)},
         {"view", given_camera ? nlohmann::json(a.camera)
                               : nlohmann::json{{"azimuth_deg", condition.view.azimuth_deg},
                                                {"distance_mm", condition.view.distance_mm},
                                                {"height_mm", condition.view.height_mm},
                                                {"aim_height_mm", condition.view.aim_height_mm}}},
         {"noise", condition.noise_flip_probability},
         {"motions", per_motion},
         {"frames", all.size()},
         {"mean_error_mm", finite_mean(all)},
         {"median_error_mm", finite_median(all)},
         {"floor_error_mm", finite_mean(concatenated(floors))},
         {"root_error_mm", finite_mean(concatenated(roots))},
         {"pose_error_mm", finite_mean(concatenated(poses))}});
  }
  std::vector<const Eigen::VectorXd*> errors;
  for (const auto& e : results) errors.push_back(&e.error_mm);
  const Eigen::VectorXd all = concatenated(errors);
  const double mean = finite_mean(all);
  const double median = finite_median(all);
  const std::string start = a.start == "truth" ? "true first frame" : "automatic";
  if (a.json) {
    print_json({{"conditions", per_condition},
                {"frames", all.size()},
                {"mean_error_mm", mean},
                {"median_error_mm", median},
                {"layers", a.tracker.layers},
                {"particles", a.tracker.particles},
                {"blur", a.blur},
                {"seed", a.tracker.seed},
                {"start", start}});
  } else {
    for (const auto& c : per_condition) {
      fmt::print("{}: {} frames, mean {:.1f} mm (floor {:.1f}, root {:.1f}, pose {:.1f})\n",
                 c["name"].get<std::string>(), c["frames"].get<long>(),
                 c["mean_error_mm"].get<double>(), c["floor_error_mm"].get<double>(),
                 c["root_error_mm"].get<double>(), c["pose_error_mm"].get<double>());
    }
    fmt::print(
        "all: {} frames, mean {:.1f} mm, median {:.1f} mm ({} layers x {} particles, {} "
        "start)\n",
        all.size(), mean, median, a.tracker.layers, a.tracker.particles, start);
  }
}

void setup(CLI::App& root) {
  auto a = std::make_shared<EvalTrackArgs>();
  auto* command = eval_command(root)->add_subcommand(
      "track",
      "Track synthetic frames of held-out motion on bodies other than the tracker's, under several "
      "views, from a start found in the frames; per-frame vertex error (mm). With --video and "
      "--truth: real video against annotated people (ground error in m, box IoU)");
  command->add_option("--motion", a->motions, "held-out motion files (synthetic frames)");
  command->add_option("--model", a->model, "motion model (duet train hmm, body frame; required)");
  command->add_option("--camera", a->camera,
                      "camera file (JSON), with --conditions own; default 320x240, f = 300 px, 4 m "
                      "from the person, 45° off their facing. With --video: the video's camera "
                      "(JSON, or a Tsai calibration .xml as PETS 2009's)");
  command->add_option("--conditions", a->conditions,
                      "standard (default): bodies other than the tracker's under several views "
                      "and noise, and the tracker's own body as one row; own: only the tracker's "
                      "body, --camera, --noise, --blur");
  command->add_option("--start", a->start,
                      "auto (default): start from the first frames' silhouettes; truth: from the "
                      "state nearest the true first frame (the thesis's setting)");
  add_tracker_flags(command, a->tracker);
  command->add_option("--image-width", a->image_width,
                      "width of the default camera's image, px (default 320; height 3/4 of it, "
                      "focal length scaled with it)");
  command->add_option("--noise", a->noise,
                      "silhouette pixel flip probability (salt and pepper), with --conditions own");
  command->add_option("--blur", a->blur, "blur of the noisy silhouette, px, with --conditions own");
  command->add_option("--frames", a->frames,
                      "track at most this many frames of each motion (with --video: of each "
                      "person's stay)");
  command->add_option_function<long>(
      "--drop-first", [a](const long& count) { a->drop_first = count; },
      "drop exactly this many frames (at the model's rate) first (default: the source's frame 0 "
      "only when it is an added rest pose, as in CMU BVH files)");
  command->add_flag("--keep-rest-pose", a->keep_rest_pose,
                    "keep frame 0 even when it looks like an added rest pose");
  command->add_option("--plot", a->plot,
                      "folder for <stem>_<condition>_error.csv and <stem>_<condition>_error.png");
  command->add_flag("--json", a->json, "print the errors as JSON");
  add_motion_read_flags(command, a->read);
  add_video_eval_flags(command, a->video);
  command->callback([a, command] {
    if (!a->video.requested()) {
      run(*a);
      return;
    }
    VideoEvalShared shared{a->camera, a->model, a->tracker, a->frames, a->json, {}};
    for (const char* flag :
         {"--motion", "--conditions", "--start", "--image-width", "--noise", "--blur", "--plot",
          "--drop-first", "--keep-rest-pose", "--unit", "--lenient", "--skeleton", "--columns"}) {
      const CLI::Option* given = command->get_option_no_throw(flag);
      if (given != nullptr && given->count() > 0) shared.synthetic_flags_given.emplace_back(flag);
    }
    run_video_eval(a->video, shared);
  });
}

}  // namespace

DUET_REGISTER_COMMAND(55, eval_track, setup);

}  // namespace duet::cli
