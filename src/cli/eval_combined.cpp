// `duet eval combined --train FILE… --test FILE… --split F1,F2,…`: on the same held-out frames,
// the normal HMM (one model on all the training data, the same total number of states) against
// the combined HMM (SPEC §8 "Comparison", thesis §7.5): log-likelihood per frame. Tracking error
// on synthetic frames is not measured here (see the report of issue #7).
#include <fmt/format.h>

#include <memory>
#include <sstream>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/error.hpp"
#include "duet/model/combined_hmm.hpp"
#include "duet/model/model_file.hpp"
#include "duet/model/motion_model.hpp"
#include "eval.hpp"
#include "plot.hpp"
#include "response_common.hpp"

namespace duet::cli {
namespace {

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
  bool json = false;
  std::string plot_dir;
  PairReadFlags read;
};

std::vector<Eigen::Index> parse_list(const std::string& text, const std::string& option) {
  std::vector<Eigen::Index> out;
  std::stringstream stream(text);
  std::string field;
  while (std::getline(stream, field, ',')) {
    try {
      std::size_t used = 0;
      out.push_back(std::stol(field, &used));
      if (used != field.size()) throw std::invalid_argument(field);
    } catch (const std::exception&) {
      throw InvalidArgument(fmt::format("{}: '{}' is not an integer", option, field));
    }
  }
  return out;
}

std::vector<MotionClip> read_all(const std::vector<std::string>& paths, const PairReadFlags& f) {
  std::vector<MotionClip> clips;
  for (const auto& path : paths) {
    clips.push_back(prepare_clip(read_motion_reporting(path, f.read).clip, path, f));
  }
  return clips;
}

void run(const EvalCombinedArgs& a) {
  std::vector<std::string> problems;
  check_pair_read_flags(a.read, problems);
  if (a.bic == !a.states_per_part.empty()) {
    problems.push_back("give exactly one of --states-per-part n1,n2,… and --bic");
  }
  throw_if_problems(problems);
  const std::vector<MotionClip> train = read_all(a.train, a.read);
  const std::vector<MotionClip> test = read_all(a.test, a.read);

  MotionModelOptions base;
  base.frame = parse_pose_frame(a.frame);
  base.eigenspace.energy = a.energy;
  if (a.dims > 0) base.eigenspace.dims = a.dims;
  CombinedHmmOptions options;
  if (!a.bic) {
    for (const Eigen::Index n : parse_list(a.states_per_part, "--states-per-part")) {
      options.states_per_part.push_back(static_cast<int>(n));
    }
  }
  options.epsilon = a.epsilon;
  options.part.baum_welch.max_iterations = a.iterations;
  options.part.baum_welch.seed = a.seed;
  options.joint.max_iterations = a.iterations;
  CombinedHmmReport report;
  const MotionModel combined =
      train_combined_motion_model(train, parse_list(a.split, "--split"), base, options, &report);
  MotionModelOptions normal_options = base;
  normal_options.hmm.states = static_cast<int>(combined.hmm.states());
  normal_options.hmm.baum_welch.max_iterations = a.iterations;
  normal_options.hmm.baum_welch.seed = a.seed;
  const MotionModel normal = train_motion_model(train, normal_options);

  nlohmann::json results = nlohmann::json::array();
  for (std::size_t i = 0; i < test.size(); ++i) {
    // Both models share the eigenspace (same frames, same deterministic fit), so the held-out
    // frames are the same vectors under both.
    if (test[i].point_names != combined.points) {
      throw InvalidArgument(
          fmt::format("{}: its points differ from the training files' points", a.test[i]));
    }
    auto per_frame = [&](const MotionModel& m) {
      const Eigen::MatrixXd reduced = m.eigenspace.project_frames(poses_in_frame(test[i], m.frame));
      return m.hmm.posteriors(reduced).step_log_likelihood;
    };
    const Eigen::VectorXd ll_normal = per_frame(normal);
    const Eigen::VectorXd ll_combined = per_frame(combined);
    const Eigen::Index frames = ll_normal.size();
    const Eigen::Index better = (ll_combined.array() > ll_normal.array()).count();
    results.push_back({{"file", a.test[i]},
                       {"frames", frames},
                       {"normal_mean_log_likelihood", ll_normal.mean()},
                       {"combined_mean_log_likelihood", ll_combined.mean()},
                       {"frames_combined_better", better},
                       {"combined_better_in_all_frames", better == frames},
                       {"normal_frame_log_likelihood", vector_to_json(ll_normal)},
                       {"combined_frame_log_likelihood", vector_to_json(ll_combined)}});
    if (!a.plot_dir.empty()) {
      std::filesystem::create_directories(a.plot_dir);
      write_line_plot_png(
          std::filesystem::path(a.plot_dir) / fmt::format("combined_ll_{}.png", i + 1),
          "Held-out log-likelihood per frame: normal vs combined HMM", "frame",
          "log P(o_t | o_1..t-1)", {{"normal HMM", ll_normal}, {"combined HMM", ll_combined}});
    }
  }
  const nlohmann::json summary = {{"states", combined.hmm.states()},
                                  {"dims", combined.eigenspace.dims()},
                                  {"fps", combined.fps},
                                  {"combined", combined.training["combined"]},
                                  {"tracking_error", "not measured"},
                                  {"tests", results}};
  if (a.json) {
    print_json(summary);
    return;
  }
  fmt::print("{} states each, {} PCA dimensions, {} fps\n", combined.hmm.states(),
             combined.eigenspace.dims(), combined.fps);
  for (const auto& r : results) {
    fmt::print(
        "{}: {} frames; mean log-likelihood a frame normal {:.4g}, combined {:.4g}; "
        "combined better in {} of {} frames\n",
        r["file"].get<std::string>(), r["frames"].get<long>(),
        r["normal_mean_log_likelihood"].get<double>(),
        r["combined_mean_log_likelihood"].get<double>(), r["frames_combined_better"].get<long>(),
        r["frames"].get<long>());
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<EvalCombinedArgs>();
  auto* command = eval_command(root)->add_subcommand(
      "combined", "Held-out log-likelihood of the normal vs the combined HMM (SPEC §8)");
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
  command->add_option("--seed", args->seed, "seed of every random choice")->capture_default_str();
  command->add_flag("--json", args->json, "print per-frame values as JSON");
  command->add_option("--plot", args->plot_dir, "write PNG plots here");
  add_pair_read_flags(command, args->read);
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(48, eval_combined, setup);

}  // namespace duet::cli
