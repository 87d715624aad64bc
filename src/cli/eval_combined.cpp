// `duet eval combined --train FILE… --test FILE… --split F1,F2,…`: on the same held-out frames,
// the normal HMM (one model on all the training data, the same total number of states) against
// the combined HMM (thesis §7.5, Figs. 7.12–7.23): held-out
// log-likelihood per frame, and the tracking error per frame (mm, mean over the 20 body
// vertices) on synthetic frames of each held-out file tracked with either model as the prior —
// the same camera, particles and seed for both, from the true first frame (evaluate_tracking,
// as `duet eval track`). The default tracks a few frames at a modest particle count; raise
// --track-frames, --layers and --particles for the full figure.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <utility>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/error.hpp"
#include "duet/model/combined_hmm.hpp"
#include "duet/model/model_file.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/render/synthetic_footage.hpp"
#include "duet/track/tracking_evaluation.hpp"
#include "eval.hpp"
#include "plot.hpp"
#include "response_common.hpp"
#include "tracker_flags.hpp"
#include "train.hpp"

namespace duet::cli {
namespace {

namespace fs = std::filesystem;

struct EvalCombinedArgs {
  std::vector<std::string> train, test;
  std::string split;
  std::string states_per_part;
  bool bic = false;
  double epsilon = 1e-3;
  double energy = 0.90;
  int dims = 0;
  std::string frame = "body";
  int iterations = 50;
  std::uint64_t seed = 1;
  // Tracking: short by default (the comparison is the point, not the absolute error).
  long track_frames = 20;  // 0: every frame
  int layers = 10;
  int particles = 128;
  int threads = 0;
  double noise = 0.0;
  bool no_track = false;
  bool json = false;
  std::string plot_dir;
  PairReadFlags read;
};

std::vector<MotionClip> read_all(const std::vector<std::string>& paths, const PairReadFlags& f) {
  std::vector<MotionClip> clips;
  for (const auto& path : paths) {
    clips.push_back(prepare_clip(read_motion_reporting(path, f.read).clip, path, f));
  }
  return clips;
}

/// The two models' per-frame values side by side. "Better" is `combined_better(c, n)` (higher
/// log-likelihood, lower error); frames where either value is not finite count as not better.
struct FrameComparison {
  Eigen::Index frames = 0;
  Eigen::Index combined_better = 0;
  nlohmann::json to_json() const {
    return {{"frames", frames},
            {"frames_combined_better", combined_better},
            {"fraction_combined_better",
             frames > 0 ? static_cast<double>(combined_better) / static_cast<double>(frames) : 0.0},
            {"combined_better_in_all_frames", frames > 0 && combined_better == frames}};
  }
};

template <typename Better>
FrameComparison compare_frames(const Eigen::VectorXd& normal, const Eigen::VectorXd& combined,
                               Better better) {
  FrameComparison c;
  c.frames = normal.size();
  for (Eigen::Index t = 0; t < c.frames; ++t) {
    if (std::isfinite(normal(t)) && std::isfinite(combined(t)) && better(combined(t), normal(t))) {
      ++c.combined_better;
    }
  }
  return c;
}

Eigen::VectorXd concatenated(const std::vector<Eigen::VectorXd>& parts) {
  Eigen::Index total = 0;
  for (const auto& p : parts) total += p.size();
  Eigen::VectorXd out(total);
  Eigen::Index at = 0;
  for (const auto& p : parts) {
    out.segment(at, p.size()) = p;
    at += p.size();
  }
  return out;
}

/// Per-frame held-out log-likelihood log P(o_t | o_1..t−1) of one clip under a motion model.
Eigen::VectorXd frame_log_likelihood(const MotionModel& model, const MotionClip& clip) {
  const Eigen::MatrixXd reduced =
      model.eigenspace.project_frames(poses_in_frame(clip, model.frame));
  return model.hmm.posteriors(reduced).step_log_likelihood;
}

/// The parsed lists of the options (all problems are thrown together).
struct ParsedLists {
  std::vector<Eigen::Index> splits;
  std::vector<int> states_per_part;  // empty with --bic
};

ParsedLists validate(const EvalCombinedArgs& a) {
  std::vector<std::string> problems;
  ParsedLists lists;
  for (const long s : parse_integer_list(a.split, "--split", 1, problems)) {
    lists.splits.push_back(s);
  }
  if (!a.bic && !a.states_per_part.empty()) {
    for (const long n : parse_integer_list(a.states_per_part, "--states-per-part", 1, problems)) {
      lists.states_per_part.push_back(static_cast<int>(n));
    }
  }
  check_pair_read_flags(a.read, problems);
  if (a.bic == !a.states_per_part.empty()) {
    problems.push_back("give exactly one of --states-per-part n1,n2,… and --bic");
  }
  BaumWelchOptions iterations;  // the cap of the parts' training and of the joint one
  iterations.max_iterations = a.iterations;
  for (const std::string& p : iterations.problems())
    if (p.starts_with("max_iterations "))
      problems.push_back(with_flag_names(p, {{"max_iterations", "--iterations"}}));
  if (a.track_frames < 0)
    problems.push_back(fmt::format("--track-frames must be ≥ 0, got {}", a.track_frames));
  for (std::string& p : annealing_flag_problems(a.layers, a.particles))
    problems.push_back(std::move(p));
  if (a.threads < 0) problems.push_back(fmt::format("--threads must be ≥ 0, got {}", a.threads));
  for (const std::string& p : SilhouetteNoise{a.noise, 0.0}.problems())
    problems.push_back(with_flag_names(p, {{"flip probability", "--noise"}}));
  if (!a.no_track && a.frame != "body") {
    problems.push_back("tracking needs body-frame models: --frame body, or --no-track");
  }
  if (!a.plot_dir.empty() && fs::exists(a.plot_dir) && !fs::is_directory(a.plot_dir))
    problems.push_back(fmt::format("--plot '{}' exists and is not a folder", a.plot_dir));
  throw_if_problems(problems);
  return lists;
}

void run(const EvalCombinedArgs& a) {
  const ParsedLists lists = validate(a);
  const std::vector<Eigen::Index>& splits = lists.splits;
  CombinedHmmOptions options;
  options.states_per_part = lists.states_per_part;
  const std::vector<MotionClip> train = read_all(a.train, a.read);
  const std::vector<MotionClip> test = read_all(a.test, a.read);

  MotionModelOptions base;
  base.frame = parse_coordinate_frame(a.frame);
  base.eigenspace.energy = a.energy;
  if (a.dims > 0) base.eigenspace.dims = a.dims;
  options.epsilon = a.epsilon;
  options.part.baum_welch.max_iterations = a.iterations;
  options.part.baum_welch.seed = a.seed;
  options.joint.max_iterations = a.iterations;
  options.joint.seed = a.seed;
  CombinedHmmReport report;
  const MotionModel combined = train_combined_motion_model(train, splits, base, options, &report);
  for (const auto& event : report.events) warn(event);
  MotionModelOptions normal_options = base;
  normal_options.hmm.states = static_cast<int>(combined.hmm.states());
  normal_options.hmm.baum_welch.max_iterations = a.iterations;
  normal_options.hmm.baum_welch.seed = a.seed;
  const MotionModel normal = train_motion_model(train, normal_options);

  BodyTrackerOptions tracker;
  tracker.annealing.layers = a.layers;
  tracker.annealing.particles = a.particles;
  tracker.annealing.threads = a.threads;
  tracker.annealing.seed = a.seed;
  SyntheticTrackingOptions synthetic;
  synthetic.noise_flip_probability = a.noise;
  synthetic.noise_seed = a.seed;
  synthetic.max_frames = a.track_frames;
  // The combined HMM is compared as the thesis compares it: following from the true first frame.
  synthetic.start_from_truth = true;

  // Every output is made before any file is written, so a failure leaves no plots behind.
  struct PlotJob {
    std::string name, title, y_label;
    std::vector<PlotSeries> series;
  };
  std::vector<PlotJob> plots;
  std::vector<Eigen::VectorXd> all_ll_normal, all_ll_combined, all_err_normal, all_err_combined;
  nlohmann::json results = nlohmann::json::array();
  for (std::size_t i = 0; i < test.size(); ++i) {
    // Both models share the eigenspace (same frames, same deterministic fit), so the held-out
    // frames are the same vectors under both.
    if (test[i].point_names != combined.points) {
      throw InvalidArgument(
          fmt::format("{}: its points differ from the training files' points", a.test[i]));
    }
    const Eigen::VectorXd ll_normal = frame_log_likelihood(normal, test[i]);
    const Eigen::VectorXd ll_combined = frame_log_likelihood(combined, test[i]);
    all_ll_normal.push_back(ll_normal);
    all_ll_combined.push_back(ll_combined);
    const FrameComparison ll =
        compare_frames(ll_normal, ll_combined, [](double c, double n) { return c > n; });
    nlohmann::json result = ll.to_json();
    result["file"] = a.test[i];
    result["normal_mean_log_likelihood"] = ll_normal.mean();
    result["combined_mean_log_likelihood"] = ll_combined.mean();
    // The mean is ruled by a few frames far outside both models (−10⁹ and below); the median
    // says what a typical frame gets.
    result["normal_median_log_likelihood"] = finite_median(ll_normal);
    result["combined_median_log_likelihood"] = finite_median(ll_combined);
    result["normal_frame_log_likelihood"] = vector_to_json(ll_normal);
    result["combined_frame_log_likelihood"] = vector_to_json(ll_combined);
    const std::string stem = fmt::format("{}_{}", i + 1, fs::path(a.test[i]).stem().string());
    // write_line_plot_png draws y ≥ 0 on a linear axis, and held-out log-likelihoods run from
    // about −10² to below −10¹⁰ a frame here: plotted as log10(1 + max(0, −log-likelihood)), so
    // lower is better, and a frame with a positive log-likelihood sits at 0.
    auto plotted = [](const Eigen::VectorXd& values) -> Eigen::VectorXd {
      return (1.0 + (-values.array()).max(0.0)).log10().matrix();
    };
    plots.push_back({fmt::format("combined_ll_{}.png", stem),
                     "Held-out log-likelihood per frame: normal vs combined HMM (lower is better)",
                     "log10(1 - LL)",
                     {{"normal HMM", plotted(ll_normal)}, {"combined HMM", plotted(ll_combined)}}});

    if (!a.no_track) {
      const Camera camera = default_evaluation_camera(test[i]);
      auto track_with = [&](const MotionModel& model, const std::string& label) {
        const long total = a.track_frames > 0 ? std::min<long>(a.track_frames, test[i].frames())
                                              : static_cast<long>(test[i].frames());
        ProgressBar progress(
            fmt::format("track {} ({})", fs::path(a.test[i]).filename().string(), label), total);
        TrackingEvaluation e = evaluate_tracking(test[i], camera, model, tracker, synthetic,
                                                 [&](long done, long) { progress.update(done); });
        progress.finish();
        return e;
      };
      const TrackingEvaluation track_normal = track_with(normal, "normal");
      const TrackingEvaluation track_combined = track_with(combined, "combined");
      all_err_normal.push_back(track_normal.error_mm);
      all_err_combined.push_back(track_combined.error_mm);
      const FrameComparison err = compare_frames(track_normal.error_mm, track_combined.error_mm,
                                                 [](double c, double n) { return c < n; });
      nlohmann::json tracking = err.to_json();
      tracking["normal_mean_error_mm"] = track_normal.mean_error_mm;
      tracking["normal_median_error_mm"] = track_normal.median_error_mm;
      tracking["combined_mean_error_mm"] = track_combined.mean_error_mm;
      tracking["combined_median_error_mm"] = track_combined.median_error_mm;
      tracking["normal_error_mm"] = vector_to_json(track_normal.error_mm);
      tracking["combined_error_mm"] = vector_to_json(track_combined.error_mm);
      result["tracking"] = tracking;
      plots.push_back(
          {fmt::format("combined_track_{}.png", stem),
           fmt::format("Tracking error per frame ({} x {}): normal vs combined HMM", a.layers,
                       a.particles),
           "mean vertex error (mm)",
           {{"normal HMM", track_normal.error_mm}, {"combined HMM", track_combined.error_mm}}});
    }
    results.push_back(result);
  }

  const Eigen::VectorXd ll_normal = concatenated(all_ll_normal);
  const Eigen::VectorXd ll_combined = concatenated(all_ll_combined);
  nlohmann::json overall =
      compare_frames(ll_normal, ll_combined, [](double c, double n) { return c > n; }).to_json();
  overall["normal_mean_log_likelihood"] = finite_mean(ll_normal);
  overall["combined_mean_log_likelihood"] = finite_mean(ll_combined);
  overall["normal_median_log_likelihood"] = finite_median(ll_normal);
  overall["combined_median_log_likelihood"] = finite_median(ll_combined);
  nlohmann::json tracking_overall = nullptr;
  if (!a.no_track) {
    const Eigen::VectorXd err_normal = concatenated(all_err_normal);
    const Eigen::VectorXd err_combined = concatenated(all_err_combined);
    tracking_overall = compare_frames(err_normal, err_combined, [](double c, double n) {
                         return c < n;
                       }).to_json();
    tracking_overall["normal_mean_error_mm"] = finite_mean(err_normal);
    tracking_overall["normal_median_error_mm"] = finite_median(err_normal);
    tracking_overall["combined_mean_error_mm"] = finite_mean(err_combined);
    tracking_overall["combined_median_error_mm"] = finite_median(err_combined);
    tracking_overall["layers"] = a.layers;
    tracking_overall["particles"] = a.particles;
    tracking_overall["noise"] = a.noise;
    tracking_overall["start"] = "true first frame";
  }

  if (!a.plot_dir.empty()) {
    fs::create_directories(a.plot_dir);
    for (const PlotJob& p : plots) {
      write_line_plot_png(fs::path(a.plot_dir) / p.name, p.title, "frame", p.y_label, p.series);
    }
  }
  std::vector<long> parts;
  for (const CombinedPart& part : report.parts) parts.push_back(static_cast<long>(part.states));
  const nlohmann::json summary = {{"states", combined.hmm.states()},
                                  {"states_per_part", parts},
                                  {"splits", splits},
                                  {"dims", combined.eigenspace.dims()},
                                  {"fps", combined.fps},
                                  {"combined", combined.training["combined"]},
                                  {"log_likelihood", overall},
                                  {"tracking", tracking_overall},
                                  {"tests", results}};
  if (a.json) {
    print_json(summary);
    return;
  }
  fmt::print("{} states ({} in the parts), {} PCA dimensions, {} fps\n", combined.hmm.states(),
             fmt::join(parts, " + "), combined.eigenspace.dims(), combined.fps);
  for (const auto& r : results) {
    fmt::print(
        "{}: {} frames; mean log-likelihood a frame normal {:.4g}, combined {:.4g}; "
        "combined better in {} of {} frames\n",
        r["file"].get<std::string>(), r["frames"].get<long>(),
        r["normal_mean_log_likelihood"].get<double>(),
        r["combined_mean_log_likelihood"].get<double>(), r["frames_combined_better"].get<long>(),
        r["frames"].get<long>());
    if (r.contains("tracking")) {
      const auto& t = r["tracking"];
      fmt::print(
          "  tracking ({} frames, {} x {}): error mean (median) normal {:.1f} ({:.1f}) mm, "
          "combined {:.1f} ({:.1f}) mm; combined better in {} of {} frames\n",
          t["frames"].get<long>(), a.layers, a.particles, t["normal_mean_error_mm"].get<double>(),
          t["normal_median_error_mm"].get<double>(), t["combined_mean_error_mm"].get<double>(),
          t["combined_median_error_mm"].get<double>(), t["frames_combined_better"].get<long>(),
          t["frames"].get<long>());
    }
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<EvalCombinedArgs>();
  auto* command = eval_command(root)->add_subcommand(
      "combined",
      "Normal vs combined HMM on held-out motion: log-likelihood and tracking error per frame "
      "(thesis §7.5)");
  command->add_option("--train", args->train, "training motion files of one person")->required();
  command->add_option("--test", args->test, "held-out motion files")->required();
  command->add_option("--split", args->split, "split frames F1,F2,… of the training files")
      ->required();
  command->add_option("--states-per-part", args->states_per_part, "n1,n2,… states of each part");
  command->add_flag("--bic", args->bic, "choose each part's states by BIC");
  command->add_option("--epsilon", args->epsilon, "starting off-block transition")
      ->capture_default_str();
  command->add_option("--energy", args->energy, "PCA energy share")->capture_default_str();
  command->add_option("--dims", args->dims, "PCA dimensions (overrides --energy)");
  command->add_option("--frame", args->frame, "pose frame")
      ->check(CLI::IsMember({"body", "room"}))
      ->capture_default_str();
  command->add_option("--iterations", args->iterations, "Baum–Welch iteration cap")
      ->capture_default_str();
  command->add_option("--seed", args->seed, "seed of training, the tracker and the noise")
      ->capture_default_str();
  command
      ->add_option("--track-frames", args->track_frames,
                   "track this many frames of each held-out file (0: all)")
      ->capture_default_str();
  command->add_option("--layers", args->layers, "annealing layers M")->capture_default_str();
  command->add_option("--particles", args->particles, "particles per layer N")
      ->capture_default_str();
  command->add_option("--threads", args->threads, "threads (0 = all cores; results do not change)")
      ->capture_default_str();
  command->add_option("--noise", args->noise, "silhouette pixel flip probability")
      ->capture_default_str();
  command->add_flag("--no-track", args->no_track, "log-likelihood only, no tracking");
  command->add_flag("--json", args->json, "print per-frame values as JSON");
  command->add_option("--plot", args->plot_dir, "write PNG plots here");
  add_pair_read_flags(command, args->read);
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(48, eval_combined, setup);

}  // namespace duet::cli
