// `duet eval respond`: trains a dual model on some pairs, generates B for held-out pairs with
// every decoder, and reports the per-frame errors (mm) beside the two baselines, with error
// curves as CSV and PNG (thesis §6.6, Figs. 6.11–6.19).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>

#include "command.hpp"
#include "common.hpp"
#include "duet/decode/evaluation.hpp"
#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"
#include "eval.hpp"
#include "plot.hpp"
#include "response_common.hpp"

namespace duet::cli {
namespace {

using FilePair = std::pair<std::string, std::string>;

struct EvalRespondArgs {
  std::vector<FilePair> train_pairs, test_pairs, split_pairs;
  double split_at = 0.5;
  std::string hhi;
  std::string action;
  int leave_out_pair = -1;
  int capped_latency = 2;
  PairReadFlags read;
  DualTrainFlags train;
  ResponseFlags response;
  std::string plot;
  bool json = false;
  // --select: inner cross-validation over this grid (README "Results", Response).
  bool select = false;
  std::string select_frames = "room,relative";
  std::string select_covariances = "full,diag";
  std::string select_dims = "3,5,7";
  std::string select_heading_frames = "100000";
};

struct Split {
  std::vector<NamedPair> train;
  std::vector<int> train_groups;  // for --select: the pair of people, else one group a pair
  std::vector<NamedPair> test;
};

std::vector<TrainingPair> pairs_of(const std::vector<NamedPair>& named) {
  std::vector<TrainingPair> out;
  out.reserve(named.size());
  for (const auto& n : named) out.push_back(n.pair);
  return out;
}

// The grid of --select: every frame × covariance × dims, and for the relative frame every
// heading average. The other training options are the command line's.
std::vector<ResponseCandidate> selection_grid(const EvalRespondArgs& a, const DualHmmOptions& base,
                                              const ResponseOptions& response,
                                              std::vector<std::string>& problems) {
  const std::size_t known = problems.size();
  const auto frames = split_fields(a.select_frames);
  const auto covariances = split_fields(a.select_covariances);
  const auto dims = parse_integer_list(a.select_dims, "--select-dims", 1, problems);
  const auto headings =
      parse_integer_list(a.select_heading_frames, "--select-heading-frames", 1, problems);
  for (const auto& f : frames)
    if (f != "room" && f != "relative")
      problems.push_back(fmt::format("--select-frames: '{}' is not room or relative", f));
  for (const auto& c : covariances)
    if (c != "full" && c != "diag")
      problems.push_back(fmt::format("--select-covariances: '{}' is not full or diag", c));
  std::vector<ResponseCandidate> grid;
  if (problems.size() != known) return grid;  // a bad list: no grid, the problems say why
  for (const auto& f : frames) {
    for (const auto& c : covariances) {
      for (const long k : dims) {
        const std::vector<long> heading_choices = f == "relative" ? headings : std::vector<long>{1};
        for (const long h : heading_choices) {
          ResponseCandidate candidate;
          candidate.training = base;
          candidate.training.frame = parse_response_frame(f);
          candidate.training.hmm.covariance =
              c == "diag" ? CovarianceType::Diagonal : CovarianceType::Full;
          candidate.training.eigenspace.dims = static_cast<int>(k);
          candidate.training.body_frame.heading_frames = static_cast<int>(h);
          candidate.response = response;
          candidate.name = f == "relative" ? fmt::format("{}/{}/{}/h{}", f, c, k, h)
                                           : fmt::format("{}/{}/{}", f, c, k);
          grid.push_back(std::move(candidate));
        }
      }
    }
  }
  return grid;
}

Split read_split(const EvalRespondArgs& a) {
  Split split;
  for (const auto& [a_path, b_path] : a.train_pairs) {
    split.train.push_back({a_path, read_pair_files(a_path, b_path, a.read)});
    split.train_groups.push_back(static_cast<int>(split.train_groups.size()));
  }
  for (const auto& [a_path, b_path] : a.test_pairs)
    split.test.push_back({a_path, read_pair_files(a_path, b_path, a.read)});
  for (const auto& [a_path, b_path] : a.split_pairs) {
    const TrainingPair whole = read_pair_files(a_path, b_path, a.read);
    const auto at = static_cast<Eigen::Index>(std::lround(a.split_at * whole.a.frames()));
    auto [first, second] = split_pair(whole, at);
    split.train.push_back({fmt::format("{} [:{}]", a_path, at), std::move(first)});
    split.train_groups.push_back(static_cast<int>(split.train_groups.size()));
    split.test.push_back({fmt::format("{} [{}:]", a_path, at), std::move(second)});
  }
  if (!a.hhi.empty()) {
    const int out = a.leave_out_pair;
    // The groups are the pairs of people (≥ 1000 apart from the one-pair groups above).
    std::vector<int> people;
    for (auto& named : read_hhi_pairs(
             a.hhi, a.action, [out](int p) { return p != out; }, a.read, &people))
      split.train.push_back(std::move(named));
    for (const int p : people) split.train_groups.push_back(1000 + p);
    for (auto& named : read_hhi_pairs(
             a.hhi, a.action, [out](int p) { return p == out; }, a.read))
      split.test.push_back(std::move(named));
  }
  return split;
}

std::vector<PlotSeries> series_of(const PairEvaluation& pair) {
  std::vector<PlotSeries> series;
  for (const auto& d : pair.decoders) series.push_back({d.name, d.error.per_frame_error_mm});
  for (const auto& name : baseline_names())
    series.push_back({name, curve_of(pair, name).per_frame_error_mm});
  return series;
}

void write_plots(const std::filesystem::path& dir, const PairEvaluation& pair) {
  std::filesystem::create_directories(dir);
  std::string stem = pair.name;
  std::replace_if(
      stem.begin(), stem.end(),
      [](char c) { return !(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'); },
      '_');
  const std::vector<PlotSeries> series = series_of(pair);
  write_file_atomically(dir / (stem + ".csv"), [&](std::ostream& out) {
    out << "frame";
    for (const auto& s : series) out << ',' << s.label << "_mm";
    out << '\n';
    for (Eigen::Index t = 0; t < pair.frames; ++t) {
      out << t;
      for (const auto& s : series) out << fmt::format(",{}", s.values[t]);
      out << '\n';
    }
  });
  write_line_plot_png(dir / (stem + ".png"), fmt::format("{}: error of generated B", pair.name),
                      "frame", "error (mm)", series);
}

void run(const EvalRespondArgs& a) {
  std::vector<std::string> problems;
  check_pair_read_flags(a.read, problems);
  const ResponseChoiceOptions choice_options = to_choice_options(a.train, problems);
  DualHmmOptions train_options = choice_options.base;
  train_options.hmm.states = a.train.states.value_or(12);
  to_options(a.response, ResponseOptions{}, problems);
  if (a.hhi.empty() != a.action.empty() || (!a.hhi.empty() && a.leave_out_pair < 0)) {
    problems.push_back("--hhi, --action and --leave-out-pair go together");
  }
  if (!(a.split_at > 0.0 && a.split_at < 1.0)) {
    problems.push_back(fmt::format("--split-at must be in (0, 1), got {}", a.split_at));
  }
  if (a.capped_latency < 0) problems.push_back("--cap must be ≥ 0");

  const std::vector<ResponseCandidate> grid =
      a.select
          ? selection_grid(a, train_options,
                           to_options(a.response, thesis_response_options(), problems), problems)
          : std::vector<ResponseCandidate>{};
  throw_if_problems(problems);
  const Split split = read_split(a);
  if (split.train.empty() || split.test.empty()) {
    throw InvalidArgument(
        "eval respond needs training and test pairs (--train-pair/--test-pair, --split-pair, or "
        "--hhi/--action/--leave-out-pair)");
  }

  DualHmm model;
  nlohmann::json selection_json;
  if (a.select) {
    ProgressBar bar(fmt::format("inner cross-validation of {} candidates", grid.size()), 1);
    const CandidateSelection selection = select_by_inner_cross_validation(
        split.train, split.train_groups, grid, a.capped_latency, a.train.threads);
    bar.finish();
    nlohmann::json scores = nlohmann::json::array();
    for (const auto& score : selection.scores)
      scores.push_back({{"candidate", score.name}, {"inner_error_mm", score.inner_error_mm}});
    selection_json = {{"chosen", grid[selection.chosen].name}, {"scores", scores}};
    model = DualHmm::train(pairs_of(split.train), grid[selection.chosen].training);
    model.record_choice(to_json(grid[selection.chosen].response), selection_json);
  } else {
    // What `duet train dual` does: the choice made on the training pairs alone.
    model = choose_response_reporting(split.train, split.train_groups, choice_options).model;
    selection_json = model.parts().selection;
  }
  const ResponseOptions base = to_options(a.response, recorded_response_options(model), problems);
  throw_if_problems(problems);
  const std::vector<DecoderSetting> settings = evaluation_settings(base, a.capped_latency);
  std::vector<PairEvaluation> results;
  ProgressBar bar("evaluating", static_cast<long>(split.test.size()));
  for (const NamedPair& test : split.test) {
    results.push_back(evaluate_pair(model, test, settings));
    bar.update(static_cast<long>(results.size()));
    if (!a.plot.empty()) write_plots(a.plot, results.back());
  }
  bar.finish();

  const nlohmann::json out = evaluation_json(model, results, base, split.train.size());
  bool all_paths_equal = out.at("online_path_equals_offline").get<bool>();
  std::vector<std::string> all_names;
  for (const auto& s : settings) all_names.push_back(s.name);
  all_names.insert(all_names.end(), baseline_names().begin(), baseline_names().end());
  const nlohmann::json& summary = out.at("mean_error_mm");
  if (a.json) {
    print_json(out);
    return;
  }
  if (selection_json.is_object() && selection_json.contains("chosen"))
    fmt::print("chosen on the training pairs: {}\n", selection_json["chosen"].get<std::string>());
  fmt::print("dual HMM: {} states, {} dims, {} frame, {} training pairs; synthesis {}\n",
             model.states(), model.dims_b(), response_frame_name(model.parts().frame),
             split.train.size(), to_string(base.synthesis));
  fmt::print("{:<40}", "mean error (mm)");
  for (const auto& n : all_names) fmt::print(" {:>17}", n);
  fmt::print("\n");
  for (const auto& r : results) {
    fmt::print("{:<40}", r.name);
    for (const auto& n : all_names) fmt::print(" {:>17.1f}", pooled_mean_error_mm({r}, n));
    fmt::print("\n");
  }
  fmt::print("{:<40}", "all test frames");
  for (const auto& n : all_names) fmt::print(" {:>17.1f}", summary[n].get<double>());
  fmt::print("\n{:<40}", "  placement / pose / lag (frames)");
  for (const auto& n : all_names) {
    const ErrorSplit sp = pooled_error_split(results, n);
    fmt::print(" {:>17}",
               fmt::format("{:.0f}/{:.0f}/{}", sp.placement_mm, sp.pose_mm, sp.lag_frames));
  }
  fmt::print("\n{:<40}", "  jump per frame (truth)");
  for (const auto& n : all_names) {
    const ErrorSplit sp = pooled_error_split(results, n);
    fmt::print(" {:>17}", fmt::format("{:.1f} ({:.1f})", sp.jump_mm, sp.truth_jump_mm));
  }
  const nlohmann::json& contact = out.at("contact");
  if (contact.contains("a_point")) {
    fmt::print("\n{:<40}", fmt::format("  contact A {} – B {} (truth {:.0f})",
                                       contact["a_point"].get<std::string>(),
                                       contact["b_point"].get<std::string>(),
                                       contact["truth"]["mean_mm"].get<double>()));
    for (const auto& n : all_names) fmt::print(" {:>17.0f}", contact[n]["mean_mm"].get<double>());
  }
  fmt::print("\nonline path equals offline Viterbi on every test input: {}\n",
             all_paths_equal ? "yes" : "NO");
}

void setup(CLI::App& root) {
  auto args = std::make_shared<EvalRespondArgs>();
  auto* command = eval_command(root)->add_subcommand(
      "respond",
      "Train a response model as `train dual` does (its choice made on the training pairs "
      "only), generate B for held-out pairs with every decoder, and report the errors (mm), "
      "split into placement, pose, lag and jumpiness, beside three baselines: B's mean pose, "
      "the nearest neighbour and the mean of the k nearest");
  command->add_option("--train-pair", args->train_pairs, "A_FILE B_FILE to train on (repeatable)");
  command->add_option("--test-pair", args->test_pairs, "A_FILE B_FILE to test on (repeatable)");
  command->add_option("--split-pair", args->split_pairs,
                      "A_FILE B_FILE: train on its first part, test on the rest (repeatable)");
  command->add_option("--split-at", args->split_at, "--split-pair: training share of the frames")
      ->capture_default_str();
  command->add_option("--hhi", args->hhi, "the hhi data folder: pick pairs from it");
  command->add_option("--action", args->action, "hhi action")
      ->check(CLI::IsMember({"shaking", "waving", "rocket", "parachute"}));
  command->add_option("--leave-out-pair", args->leave_out_pair,
                      "hhi pair of people to test on; the action's other pairs train");
  command->add_option("--cap", args->capped_latency, "latency cap of the capped online decoder")
      ->capture_default_str();
  add_pair_read_flags(command, args->read);
  add_dual_train_flags(command, args->train);
  add_response_flags(command, args->response, /*with_decoder=*/false, /*with_synthesis=*/false);
  command->add_flag("--select", args->select,
                    "choose frame, covariance and dimensions by leave-one-pair-of-people-out "
                    "cross-validation on the training pairs only (other options as given)");
  command->add_option("--select-frames", args->select_frames, "--select: frames to try")
      ->capture_default_str();
  command
      ->add_option("--select-covariances", args->select_covariances, "--select: covariances to try")
      ->capture_default_str();
  command->add_option("--select-dims", args->select_dims, "--select: PCA dimensions to try")
      ->capture_default_str();
  command
      ->add_option("--select-heading-frames", args->select_heading_frames,
                   "--select: relative frame's heading averages to try (100000: the whole input "
                   "so far)")
      ->capture_default_str();

  command->add_option("--plot", args->plot, "folder for per-frame error CSVs and PNG plots");
  command->add_flag("--json", args->json, "print the results as JSON");
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(47, eval_respond, setup);

}  // namespace duet::cli
