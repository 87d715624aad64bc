// `duet train hmm`: PCA eigenspace + Gaussian HMM of one person's motion from several clips,
// written as one model file of kind "hmm" (thesis §4.3).
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <memory>

#include "command.hpp"
#include "common.hpp"
#include "duet/body/body_model.hpp"
#include "duet/io/error.hpp"
#include "duet/io/motion_file.hpp"
#include "duet/model/eigenspace.hpp"
#include "duet/model/gaussian_hmm.hpp"
#include "duet/model/model_file.hpp"
#include "duet/model/motion_model.hpp"
#include "train.hpp"

namespace duet::cli {
namespace {

struct TrainHmmArgs {
  std::vector<std::string> inputs;
  double fps = 30.0;
  double energy = 0.90;
  int dims = 0;  // 0: chosen by --energy
  int states = 0;
  std::string covariance = "full";
  int iterations = 100;
  double tolerance = 1e-5;
  std::uint64_t seed = 1;
  int threads = 1;
  std::string out;
  std::string frame = "body";
  FirstFrameFlags first;
  bool json = false;
  bool vertices = false;
  MotionReadFlags read;
};

// The library's options the flags give (--frame and --covariance are checked by their parser).
MotionModelOptions to_options(const TrainHmmArgs& a) {
  MotionModelOptions options;
  options.frame = parse_coordinate_frame(a.frame);
  options.eigenspace.energy = a.energy;
  if (a.dims != 0) options.eigenspace.dims = a.dims;
  options.hmm.states = a.states;
  options.hmm.covariance = a.covariance == "diag" ? CovarianceType::Diagonal : CovarianceType::Full;
  options.hmm.baum_welch.max_iterations = a.iterations;
  options.hmm.baum_welch.tolerance = a.tolerance;
  options.hmm.baum_welch.threads = a.threads;
  options.hmm.baum_welch.seed = a.seed;
  return options;
}

void validate_args(const TrainHmmArgs& a) {
  std::vector<std::string> problems;
  a.first.to_options(a.fps, problems);  // --fps, --drop-first, --keep-rest-pose
  for (const std::string& p : to_options(a).problems())
    problems.push_back(with_flag_names(p, {{"energy share", "--energy"},
                                           {"dims", "--dims"},
                                           {"states", "--states"},
                                           {"max_iterations", "--iterations"},
                                           {"tolerance", "--tol"},
                                           {"threads", "--threads"}}));
  if (!problems.empty()) throw InvalidArgument(fmt::format("{}", fmt::join(problems, "; ")));
}

// The inputs with every folder replaced by the skeleton and marker files directly in it (BVH,
// AMC, C3D, TRC; not CSV or text, which a folder of labels and notes also holds), by name.
std::vector<std::string> expand_folders(const std::vector<std::string>& inputs) {
  std::vector<std::string> out;
  for (const std::string& input : inputs) {
    if (!std::filesystem::is_directory(input)) {
      out.push_back(input);
      continue;
    }
    std::vector<std::string> files;
    for (const auto& entry : std::filesystem::directory_iterator(input)) {
      const std::string format = format_from_extension(entry.path());
      if (entry.is_regular_file() &&
          (format == "bvh" || format == "amc" || format == "c3d" || format == "trc")) {
        files.push_back(entry.path().string());
      }
    }
    if (files.empty()) {
      throw InvalidArgument(
          fmt::format("{}: the folder holds no BVH, AMC, C3D or TRC file", input));
    }
    std::sort(files.begin(), files.end());
    out.insert(out.end(), files.begin(), files.end());
  }
  return out;
}

void run(const TrainHmmArgs& args) {
  validate_args(args);
  TrainHmmArgs a = args;
  a.inputs = expand_folders(args.inputs);
  std::vector<MotionClip> clips;
  Eigen::Index total_frames = 0;
  std::vector<Eigen::Index> dropped;
  for (const std::string& path : a.inputs) {
    PreparedClip prepared = read_prepared_clip(path, a.read, a.fps, a.first);
    dropped.push_back(prepared.dropped_first);
    clips.push_back(std::move(prepared.clip));
  }
  // Inputs named differently (CMU and Bandai Namco BVH, say) pool the body model's vertices,
  // each through the built-in mapping its points fit.
  const bool vertices =
      a.vertices || std::any_of(clips.begin(), clips.end(), [&](const MotionClip& clip) {
        return clip.point_names != clips.front().point_names;
      });
  for (std::size_t i = 0; i < clips.size(); ++i) {
    MotionClip& clip = clips[i];
    const std::string& path = a.inputs[i];
    if (vertices) {
      const auto mapping = find_vertex_mapping(clip.point_names);
      if (!mapping) {
        throw InvalidArgument(fmt::format(
            "{}: no built-in body mapping fits its points (needed to pool inputs whose points "
            "differ)",
            path));
      }
      clip = body_vertices(clip, *mapping);
    }
    if (i > 0) {
      // Every clip is laid out like the first, matching points by name.
      clip.positions_mm = columns_for_points(clip, clips.front().point_names, path);
      clip.point_names = clips.front().point_names;
    }
    total_frames += clip.frames();
  }

  MotionModelOptions options = to_options(a);
  ProgressBar bar("training HMM", a.iterations);
  options.hmm.baum_welch.progress = [&bar](const BaumWelchProgress& p) { bar.update(p.iteration); };
  BaumWelchReport report;
  MotionModel model = train_motion_model(clips, options, &report);
  bar.finish();

  // The frames dropped from the start of each input, one number when it is the same for all
  // (so a model whose added rest poses were found equals one trained with --drop-first 1).
  const bool same_dropped =
      std::all_of(dropped.begin(), dropped.end(), [&](Eigen::Index d) { return d == dropped[0]; });
  model.training = {
      {"inputs", a.inputs},
      {"frames", total_frames},
      {"drop_first", same_dropped ? nlohmann::json(dropped.front()) : nlohmann::json(dropped)},
      {"iterations", report.iterations},
      {"converged", report.converged},
      {"log_likelihood", report.log_likelihood},
      {"events", report.events},
      {"seed", a.seed}};
  save_motion_model(a.out, model);
  for (const auto& event : report.events) warn(event);

  const Eigenspace& space = model.eigenspace;
  nlohmann::json summary = model.training;
  summary["model"] = a.out;
  summary["frame"] = a.frame;
  summary["input_dims"] = space.input_dims();
  summary["dims"] = space.dims();
  summary["energy"] = space.kept_energy();
  summary["states"] = model.hmm.states();
  summary["covariance"] = a.covariance;
  summary["fps"] = a.fps;
  if (a.json) {
    print_json(summary);
    return;
  }
  fmt::print("{}: HMM of {} states on {} PCA dimensions ({:.1f} % of the energy of {}), {} frame\n",
             a.out, model.hmm.states(), space.dims(), 100.0 * space.kept_energy(),
             space.input_dims(), a.frame);
  fmt::print("  {} frames from {} inputs at {} fps; {} iterations{}, log-likelihood {:.6g}\n",
             total_frames, a.inputs.size(), a.fps, report.iterations,
             report.converged ? " (converged)" : "", report.log_likelihood.back());
}

void setup(CLI::App& root) {
  auto args = std::make_shared<TrainHmmArgs>();
  auto* command = train_command(root)->add_subcommand(
      "hmm", "Fit a PCA eigenspace and a Gaussian HMM of one person's motion (thesis §4.3)");
  command
      ->add_option("--input", args->inputs,
                   "motion files or folders of them (frames pooled; a folder: its BVH, AMC, C3D "
                   "and TRC files)")
      ->required();
  command->add_option("--fps", args->fps, "resample every input to this rate")
      ->capture_default_str();
  auto* energy = command
                     ->add_option("--energy", args->energy,
                                  "keep the fewest PCA dimensions holding this energy share")
                     ->capture_default_str();
  command->add_option("--dims", args->dims, "keep exactly this many PCA dimensions")
      ->excludes(energy);
  command->add_option("--states", args->states, "hidden states")->required();
  command->add_option("--covariance", args->covariance, "state covariance")
      ->check(CLI::IsMember({"full", "diag"}))
      ->capture_default_str();
  command->add_option("--iterations", args->iterations, "Baum–Welch iteration cap")
      ->capture_default_str();
  command
      ->add_option("--tol", args->tolerance,
                   "stop when log-likelihood gains less than this per frame")
      ->capture_default_str();
  command->add_option("--seed", args->seed, "seed of every random choice")->capture_default_str();
  command->add_option("--threads", args->threads, "threads over sequences (0: all cores)")
      ->capture_default_str();
  command->add_option("--out", args->out, "model file to write")->required();
  command
      ->add_option("--frame", args->frame,
                   "pose frame: body (each frame moved to the person's root, facing +Z — what "
                   "the tracker needs) or room")
      ->check(CLI::IsMember({"body", "room"}))
      ->capture_default_str();
  add_first_frame_flags(command, args->first);
  command->add_flag("--vertices", args->vertices,
                    "pool the body model's 20 vertices (each input through its built-in "
                    "mapping) rather than the inputs' own points; implied when the inputs' points "
                    "differ");
  command->add_flag("--json", args->json, "print a JSON summary");
  add_motion_read_flags(command, args->read);
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(40, train_hmm, setup);

}  // namespace duet::cli
