// `duet train combined`: the combined HMM of one person's motion (thesis §7.3–7.4) —
// one HMM per part of the split inputs, joined and re-estimated — written as a motion model of
// kind "hmm" (so `duet score` and the tracker load it like any HMM), parts in its training record.
#include <fmt/format.h>

#include <memory>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/error.hpp"
#include "duet/model/combined_hmm.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/segment/split_points.hpp"
#include "response_common.hpp"
#include "train.hpp"

namespace duet::cli {
namespace {

struct TrainCombinedArgs {
  std::vector<std::string> inputs;
  std::string split = "auto";
  std::string dual_model;
  std::vector<std::string> pair;
  int element = 15;
  double threshold = -1.0;
  int window = 10;
  std::string states_per_part;
  bool bic = false;
  int bic_min = 2, bic_max = 20;
  double epsilon = 1e-3;
  double energy = 0.90;
  int dims = 0;
  std::string frame = "body";
  int iterations = 50;
  std::uint64_t seed = 1;
  std::string out;
  bool json = false;
  PairReadFlags read;
};

void run(const TrainCombinedArgs& a) {
  std::vector<std::string> problems;
  check_pair_read_flags(a.read, problems);
  if (a.split == "auto" && (a.dual_model.empty() || a.pair.size() != 2)) {
    problems.push_back("--split auto needs --model DUAL and --pair A B");
  }
  if (a.bic == !a.states_per_part.empty()) {
    problems.push_back("give exactly one of --states-per-part n1,n2,… and --bic");
  }
  BaumWelchOptions iterations;  // the cap of the parts' training and of the joint one
  iterations.max_iterations = a.iterations;
  for (const std::string& p : iterations.problems())
    if (p.starts_with("max_iterations "))
      problems.push_back(with_flag_names(p, {{"max_iterations", "--iterations"}}));
  const std::vector<long> given_splits =
      a.split == "auto" ? std::vector<long>{} : parse_integer_list(a.split, "--split", 1, problems);
  const std::vector<long> given_states =
      a.bic || a.states_per_part.empty()
          ? std::vector<long>{}
          : parse_integer_list(a.states_per_part, "--states-per-part", 1, problems);
  throw_if_problems(problems);

  std::vector<MotionClip> clips;
  for (const std::string& path : a.inputs) {
    clips.push_back(prepare_clip(read_motion_reporting(path, a.read.read).clip, path, a.read));
  }
  std::vector<Eigen::Index> splits;
  nlohmann::json split_record;
  if (a.split == "auto") {
    const DualHmm dual = DualHmm::load(a.dual_model);
    PairReadFlags pair_flags = a.read;
    pair_flags.fps = dual.parts().fps;
    const TrainingPair pair = read_pair_files(a.pair[0], a.pair[1], pair_flags);
    SplitOptions options;
    options.element = a.element;
    if (a.threshold >= 0.0) options.threshold = a.threshold;
    const PairSplit found = split_pair(dual, pair, a.window, options);
    splits = rescale_frames(found.split.splits, dual.parts().fps, a.read.fps);
    split_record = {{"auto", true},
                    {"splits_at_model_rate", found.split.splits},
                    {"threshold", found.split.threshold}};
  } else {
    splits.assign(given_splits.begin(), given_splits.end());
    split_record = {{"auto", false}};
  }

  MotionModelOptions base;
  base.frame = parse_coordinate_frame(a.frame);
  base.eigenspace.energy = a.energy;
  if (a.dims > 0) base.eigenspace.dims = a.dims;
  CombinedHmmOptions options;
  for (const long n : given_states) options.states_per_part.push_back(static_cast<int>(n));
  options.bic_min_states = a.bic_min;
  options.bic_max_states = a.bic_max;
  options.epsilon = a.epsilon;
  options.part.baum_welch.max_iterations = a.iterations;
  options.part.baum_welch.seed = a.seed;
  options.joint.max_iterations = a.iterations;
  options.joint.seed = a.seed;
  CombinedHmmReport report;
  MotionModel model = train_combined_motion_model(clips, splits, base, options, &report);
  model.training["inputs"] = a.inputs;
  model.training["split"] = split_record;
  model.training["seed"] = a.seed;
  save_motion_model(a.out, model);
  for (const auto& event : report.events) warn(event);

  nlohmann::json summary = model.training;
  summary["model"] = a.out;
  summary["states"] = model.hmm.states();
  summary["dims"] = model.eigenspace.dims();
  summary["energy"] = model.eigenspace.kept_energy();
  summary["fps"] = model.fps;
  if (a.json) {
    print_json(summary);
    return;
  }
  fmt::print("{}: combined HMM of {} states in {} parts on {} PCA dimensions ({:.1f} % energy)\n",
             a.out, model.hmm.states(), report.parts.size(), model.eigenspace.dims(),
             100.0 * model.eigenspace.kept_energy());
  fmt::print("  splits at {} (frames at {} fps)\n", fmt::join(splits, ", "), model.fps);
  for (std::size_t k = 0; k < report.parts.size(); ++k) {
    fmt::print("  part {}: {} states from {} frames\n", k + 1, report.parts[k].states,
               report.parts[k].frames);
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<TrainCombinedArgs>();
  auto* command = train_command(root)->add_subcommand(
      "combined", "Train one HMM per part of a split motion and join them (thesis §7.4)");
  command->add_option("--input", args->inputs, "motion files of one person")->required();
  command->add_option("--split", args->split, "auto, or the split frames F1,F2,… (at --fps)")
      ->capture_default_str();
  command->add_option("--model", args->dual_model, "dual model for --split auto");
  command->add_option("--pair", args->pair, "A_FILE B_FILE for --split auto")->expected(2);
  command->add_option("--element", args->element, "top-hat element for --split auto (frames)")
      ->capture_default_str();
  command->add_option("--threshold", args->threshold, "peak height for --split auto (mm)");
  command->add_option("--window", args->window, "windowed Viterbi's T for --split auto")
      ->capture_default_str();
  command->add_option("--states-per-part", args->states_per_part, "n1,n2,… states of each part");
  command->add_flag("--bic", args->bic, "choose each part's states by BIC");
  command->add_option("--bic-min", args->bic_min, "smallest BIC candidate")->capture_default_str();
  command->add_option("--bic-max", args->bic_max, "largest BIC candidate")->capture_default_str();
  command->add_option("--epsilon", args->epsilon, "starting off-block transition")
      ->capture_default_str();
  command->add_option("--energy", args->energy, "PCA energy share")->capture_default_str();
  command->add_option("--dims", args->dims, "PCA dimensions (overrides --energy)");
  command->add_option("--frame", args->frame, "pose frame")
      ->check(CLI::IsMember({"body", "room"}))
      ->capture_default_str();
  command->add_option("--iterations", args->iterations, "Baum–Welch iteration cap")
      ->capture_default_str();
  command->add_option("--seed", args->seed, "seed of every random choice")->capture_default_str();
  command->add_option("--out", args->out, "model file to write")->required();
  command->add_flag("--json", args->json, "print a JSON summary");
  add_pair_read_flags(command, args->read);
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(42, train_combined, setup);

}  // namespace duet::cli
