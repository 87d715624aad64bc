// `duet train dual`: the dual-input HMM of (A, B) pairs — the character's response model —
// written as one model file of kind "dual" (issue #4, SPEC §6).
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
  const DualHmmOptions options = to_options(a.train, problems);
  throw_if_problems(problems);

  std::vector<TrainingPair> pairs;
  Eigen::Index frames = 0;
  for (const auto& [a_path, b_path] : a.pairs) {
    pairs.push_back(read_pair_files(a_path, b_path, a.read));
    frames += pairs.back().a.frames();
  }
  DualHmmReport report;
  const DualHmm model = train_dual_reporting(pairs, options, report);
  model.save(a.out);

  const auto& parts = model.parts();
  nlohmann::json summary = {{"model", a.out},
                            {"pairs", a.pairs},
                            {"frames", frames},
                            {"fps", a.read.fps},
                            {"frame", to_string(parts.frame)},
                            {"states", model.states()},
                            {"dims", model.dims_b()},
                            {"dims_a", model.dims_a()},
                            {"dims_b", model.dims_b()},
                            {"energy", parts.eigenspace_b.kept_energy()},
                            {"energy_a", parts.eigenspace_a.kept_energy()},
                            {"pooled_eigenspace", parts.pooled_eigenspace},
                            {"covariance", a.train.covariance},
                            {"iterations", report.baum_welch.iterations},
                            {"converged", report.baum_welch.converged},
                            {"log_likelihood", report.baum_welch.log_likelihood},
                            {"seed", a.train.seed},
                            {"points_a", parts.point_names_a},
                            {"points_b", parts.point_names_b},
                            {"warnings", report.warnings},
                            {"events", report.baum_welch.events}};
  if (a.json) {
    print_json(summary);
    return;
  }
  fmt::print("{}: dual HMM of {} states on {} PCA dimensions ({:.1f} % of the energy), {} frame\n",
             a.out, model.states(), model.dims_b(), 100.0 * parts.eigenspace_b.kept_energy(),
             to_string(parts.frame));
  fmt::print(
      "  {} frames from {} pairs at {} fps; {} iterations{}, log-likelihood {:.6g}\n", frames,
      pairs.size(), a.read.fps, report.baum_welch.iterations,
      report.baum_welch.converged ? " (converged)" : "",
      report.baum_welch.log_likelihood.empty() ? 0.0 : report.baum_welch.log_likelihood.back());
}

void setup(CLI::App& root) {
  auto args = std::make_shared<TrainDualArgs>();
  auto* command = train_command(root)->add_subcommand(
      "dual",
      "Fit the dual-input HMM of (A, B) pairs: the character B's response to A (SPEC §6). "
      "The added T-pose at frame 0 of CMU BVH files is found and dropped");
  command->add_option("--pair", args->pairs, "A_FILE B_FILE: one time-aligned pair (repeatable)")
      ->required();
  add_pair_read_flags(command, args->read);
  add_dual_train_flags(command, args->train, /*states_required=*/true);
  command->add_option("--out", args->out, "model file to write")->required();
  command->add_flag("--json", args->json, "print a JSON summary");
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(41, train_dual, setup);

}  // namespace duet::cli
