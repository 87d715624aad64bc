// `duet train dual`: the character's response model of (A, B) pairs — the dual-input HMM and
// how it answers, chosen on the training pairs — written as one model file of kind "dual".
#include <fmt/format.h>

#include <memory>
#include <utility>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/error.hpp"
#include "response_common.hpp"
#include "train.hpp"

namespace duet::cli {
namespace {

struct TrainDualArgs {
  std::vector<std::pair<std::string, std::string>> pairs;
  PairReadFlags read;
  DualTrainFlags train;
  std::string out;
  bool json = false;
};

void run(const TrainDualArgs& a) {
  std::vector<std::string> problems;
  check_pair_read_flags(a.read, problems);
  const ResponseChoiceOptions options = to_choice_options(a.train, problems);
  throw_if_problems(problems);

  std::vector<NamedPair> pairs;
  std::vector<int> groups;
  Eigen::Index frames = 0;
  for (const auto& [a_path, b_path] : a.pairs) {
    pairs.push_back({a_path, read_pair_files(a_path, b_path, a.read)});
    // Each pair its own group: nothing says which pairs share people.
    groups.push_back(static_cast<int>(groups.size()));
    frames += pairs.back().pair.a.frames();
  }
  const ResponseChoice choice = choose_response_reporting(pairs, groups, options);
  const DualHmm& model = choice.model;
  model.save(a.out);

  const auto& parts = model.parts();
  nlohmann::json summary = {
      {"model", a.out},
      {"pairs", a.pairs},
      {"frames", frames},
      {"turned_copies", choice.report.turned_copies},
      {"fps", a.read.fps},
      {"frame", response_frame_name(parts.frame)},
      {"states", model.states()},
      {"dims", model.dims_b()},
      {"dims_a", model.dims_a()},
      {"dims_b", model.dims_b()},
      {"energy", parts.eigenspace_b.kept_energy()},
      {"energy_a", parts.eigenspace_a.kept_energy()},
      {"pooled_eigenspace", parts.pooled_eigenspace},
      {"covariance", parts.emission_b.covariance_type() == CovarianceType::Full ? "full" : "diag"},
      {"iterations", choice.report.baum_welch.iterations},
      {"converged", choice.report.baum_welch.converged},
      {"log_likelihood", choice.report.baum_welch.log_likelihood},
      {"warnings", choice.report.warnings},
      {"events", choice.report.baum_welch.events},
      {"chosen", choice.chosen},
      {"response", parts.response},
      {"selection", parts.selection},
      {"seed", a.train.seed},
      {"points_a", parts.point_names_a},
      {"points_b", parts.point_names_b}};
  if (a.json) {
    print_json(summary);
    return;
  }
  fmt::print("{}: dual HMM of {} states on {} PCA dimensions ({:.1f} % of the energy), {} frame\n",
             a.out, model.states(), model.dims_b(), 100.0 * parts.eigenspace_b.kept_energy(),
             response_frame_name(parts.frame));
  fmt::print("  {} frames from {} pairs at {} fps; chosen on {} inner folds: {}\n", frames,
             pairs.size(), a.read.fps, choice.folds, choice.chosen);
  if (choice.report.turned_copies > 0)
    fmt::print("  also trained on {} turned copies of pairs (no pair stood that way round)\n",
               choice.report.turned_copies);
}

void setup(CLI::App& root) {
  auto args = std::make_shared<TrainDualArgs>();
  auto* command = train_command(root)->add_subcommand(
      "dual",
      "Fit the response model of (A, B) pairs: the character B's answer to A. Without "
      "configuration flags it chooses frame, states, synthesis, neighbours and lag by inner "
      "validation on the training pairs and records the choice in the model. The added T-pose "
      "at frame 0 of CMU BVH files is found and dropped");
  command->add_option("--pair", args->pairs, "A_FILE B_FILE: one time-aligned pair (repeatable)")
      ->required();
  add_pair_read_flags(command, args->read);
  add_dual_train_flags(command, args->train);
  command->add_option("--out", args->out, "model file to write")->required();
  command->add_flag("--json", args->json, "print a JSON summary");
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(41, train_dual, setup);

}  // namespace duet::cli
