// `duet eval track --motion FILE… --model HMM [--camera cam.json] …`: the tracker on synthetic
// frames of held-out motion (SPEC §5 "Synthetic frames", thesis §5.3.6, Figs. 5.8–5.10). Each
// motion is rendered through the camera (exact ray-cast silhouette and shaded frame; silhouette
// noise as add_silhouette_noise), tracked from its TRUE first frame (the tracker is initialised
// with the state nearest the real frame-0 pose, so the figure measures following, not finding),
// and scored per frame by the mean 3D distance over the 20 body vertices (mm).
// Without --camera: default_evaluation_camera (320×240, f = 300 px, 4 m from the person).
#include <fmt/format.h>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/atomic_file.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/track/tracking_evaluation.hpp"
#include "duet/vision/camera.hpp"
#include "eval.hpp"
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
  bool json = false;
  MotionReadFlags read;
};

void validate(const EvalTrackArgs& a) {
  std::string problems;
  check_tracker_flags(a.tracker, problems);
  if (!(a.noise >= 0.0 && a.noise <= 1.0))
    problems += fmt::format("; --noise is a flip probability in [0, 1], got {}", a.noise);
  if (!(a.blur >= 0.0)) problems += fmt::format("; --blur must be ≥ 0 px, got {}", a.blur);
  if (a.frames < 0) problems += fmt::format("; --frames must be ≥ 0, got {}", a.frames);
  if (a.image_width < 4 || a.image_width > 4096 || a.image_width % 4 != 0)
    problems +=
        fmt::format("; --image-width must be a multiple of 4 in 4..4096, got {}", a.image_width);
  if (!a.camera.empty() && a.image_width != 320)
    problems += "; --image-width sets the default camera; give it or --camera, not both";
  if (a.drop_first && *a.drop_first < 0)
    problems += fmt::format("; --drop-first must be ≥ 0, got {}", *a.drop_first);
  if (a.drop_first && a.keep_rest_pose)
    problems += "; give --drop-first N or --keep-rest-pose, not both";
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

void run(const EvalTrackArgs& a) {
  validate(a);
  const MotionModel model = load_motion_model(a.model);
  std::optional<Camera> given_camera;
  if (!a.camera.empty()) given_camera = read_camera(a.camera);

  BodyTrackerOptions tracker = a.tracker.to_options();
  SyntheticTrackingOptions synthetic;
  synthetic.noise_flip_probability = a.noise;
  synthetic.noise_blur_sigma_px = a.blur;
  synthetic.noise_seed = a.tracker.seed;
  synthetic.max_frames = a.frames;

  std::vector<TrackingEvaluation> results;
  nlohmann::json per_motion = nlohmann::json::array();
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
    MotionClip ordered;
    ordered.point_names = model.points;
    ordered.fps = clip.fps;
    ordered.positions_mm = columns_for_points(clip, model.points, path);
    const Camera camera =
        given_camera ? *given_camera : default_evaluation_camera(ordered, a.image_width);
    const long total = a.frames > 0 ? std::min<long>(a.frames, ordered.frames()) : ordered.frames();
    ProgressBar progress(fmt::format("eval track {}", fs::path(path).filename().string()), total);
    results.push_back(evaluate_tracking(ordered, camera, model, tracker, synthetic,
                                        [&](long done, long) { progress.update(done); }));
    progress.finish();
    const TrackingEvaluation& e = results.back();
    if (!a.plot.empty()) {
      fs::create_directories(a.plot);
      const std::string stem = fs::path(path).stem().string();
      write_error_csv(fs::path(a.plot) / (stem + "_error.csv"), e);
      write_line_plot_png(
          fs::path(a.plot) / (stem + "_error.png"),
          fmt::format("tracking error, {} ({} x {})", stem, a.tracker.layers, a.tracker.particles),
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
         {"evaluations_per_s", e.seconds_tracking > 0.0 ? e.evaluations / e.seconds_tracking : 0.0},
         {"tracking_fps",
          e.seconds_tracking > 0.0 ? e.error_mm.size() / e.seconds_tracking : 0.0}});
  }
  Eigen::Index all_frames = 0;
  for (const auto& e : results) all_frames += e.error_mm.size();
  Eigen::VectorXd all(all_frames);
  Eigen::Index at = 0;
  for (const auto& e : results) {
    all.segment(at, e.error_mm.size()) = e.error_mm;
    at += e.error_mm.size();
  }
  const double mean = finite_mean(all);
  const double median = finite_median(all);
  if (a.json) {
    print_json({{"motions", per_motion},
                {"frames", all_frames},
                {"mean_error_mm", mean},
                {"median_error_mm", median},
                {"layers", a.tracker.layers},
                {"particles", a.tracker.particles},
                {"noise", a.noise},
                {"blur", a.blur},
                {"seed", a.tracker.seed},
                {"start", "true first frame"}});
  } else {
    for (const auto& m : per_motion) {
      fmt::print("{}: {} frames, mean {:.1f} mm, median {:.1f} mm\n",
                 m["motion"].get<std::string>(), m["frames"].get<long>(),
                 m["mean_error_mm"].get<double>(), m["median_error_mm"].get<double>());
    }
    fmt::print("all: {} frames, mean {:.1f} mm, median {:.1f} mm ({} layers x {} particles)\n",
               all_frames, mean, median, a.tracker.layers, a.tracker.particles);
  }
}

void setup(CLI::App& root) {
  auto a = std::make_shared<EvalTrackArgs>();
  auto* command = eval_command(root)->add_subcommand(
      "track",
      "Track synthetic frames of held-out motion from its true first frame; per-frame vertex "
      "error (mm)");
  command->add_option("--motion", a->motions, "held-out motion files")->required();
  command->add_option("--model", a->model, "motion model (duet train hmm, body frame)")->required();
  command->add_option("--camera", a->camera,
                      "camera file (JSON); default 320x240, f = 300 px, 4 m from the person, 45° "
                      "off their facing");
  add_tracker_flags(command, a->tracker);
  command->add_option("--image-width", a->image_width,
                      "width of the default camera's image, px (default 320; height 3/4 of it, "
                      "focal length scaled with it)");
  command->add_option("--noise", a->noise, "silhouette pixel flip probability (salt and pepper)");
  command->add_option("--blur", a->blur, "blur of the noisy silhouette, px");
  command->add_option("--frames", a->frames, "track at most this many frames of each motion");
  command->add_option_function<long>(
      "--drop-first", [a](const long& count) { a->drop_first = count; },
      "drop exactly this many frames (at the model's rate) first (default: the source's frame 0 "
      "only when it is an added rest pose, as in CMU BVH files)");
  command->add_flag("--keep-rest-pose", a->keep_rest_pose,
                    "keep frame 0 even when it looks like an added rest pose");
  command->add_option("--plot", a->plot, "folder for <stem>_error.csv and <stem>_error.png");
  command->add_flag("--json", a->json, "print the errors as JSON");
  add_motion_read_flags(command, a->read);
  command->callback([a] { run(*a); });
}

}  // namespace

DUET_REGISTER_COMMAND(55, eval_track, setup);

}  // namespace duet::cli
