#include "response_common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "duet/io/clip_ops.hpp"
#include "duet/io/clip_preparation.hpp"
#include "duet/io/error.hpp"
#include "duet/io/hhi.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/text_table.hpp"

namespace duet::cli {

void add_pair_read_flags(CLI::App* command, PairReadFlags& flags) {
  command->add_option("--fps", flags.fps, "resample every input to this rate")
      ->capture_default_str();
  add_first_frame_flags(command, flags.first, "every file");
  add_motion_read_flags(command, flags.read);
}

void check_pair_read_flags(const PairReadFlags& flags, std::vector<std::string>& problems) {
  flags.first.to_options(flags.fps, problems);
}

namespace {
ClipPreparationOptions preparation_options(const PairReadFlags& flags) {
  std::vector<std::string> problems;
  const ClipPreparationOptions options = flags.first.to_options(flags.fps, problems);
  throw_if_problems(problems);
  return options;
}
}  // namespace

MotionClip prepare_clip(MotionClip clip, const std::string& name, const PairReadFlags& flags) {
  PreparedClip prepared = prepare_motion_clip(std::move(clip), name, preparation_options(flags));
  warn_preparation(prepared);
  return std::move(prepared.clip);
}

TrainingPair prepare_pair(MotionClip a, MotionClip b, const std::string& name,
                          const PairReadFlags& flags) {
  std::vector<MotionClip> clips;
  clips.push_back(std::move(a));
  clips.push_back(std::move(b));
  std::vector<PreparedClip> prepared = prepare_aligned_clips(
      std::move(clips), {name + " (A)", name + " (B)"}, preparation_options(flags));
  for (const PreparedClip& p : prepared) warn_preparation(p);
  TrainingPair pair{std::move(prepared[0].clip), std::move(prepared[1].clip)};
  const Eigen::Index frames = std::min(pair.a.frames(), pair.b.frames());
  if (pair.a.frames() != pair.b.frames()) {
    warn(fmt::format("{}: A has {} frames and B {} at {} fps; both cut to {}", name,
                     pair.a.frames(), pair.b.frames(), flags.fps, frames));
    pair.a = slice_frames(pair.a, 0, frames);
    pair.b = slice_frames(pair.b, 0, frames);
  }
  return pair;
}

TrainingPair read_pair_files(const std::string& a_path, const std::string& b_path,
                             const PairReadFlags& flags) {
  return prepare_pair(read_motion_reporting(a_path, flags.read).clip,
                      read_motion_reporting(b_path, flags.read).clip, a_path + " + " + b_path,
                      flags);
}

std::vector<NamedPair> read_hhi_pairs(const std::filesystem::path& root, const std::string& action,
                                      const std::function<bool(int pair)>& keep,
                                      const PairReadFlags& flags, std::vector<int>* people) {
  std::vector<NamedPair> out;
  for (const hhi::Recording& recording : hhi::list_recordings(root)) {
    if (recording.action != action || !keep(recording.pair)) continue;
    std::vector<std::string> warnings;
    hhi::Pair read = hhi::read_pair(recording, flags.read.to_options(), warnings);
    for (const auto& w : warnings) warn(w);
    const std::string name =
        fmt::format("{}/pair_{}_rec_{}", recording.action, recording.pair, recording.recording);
    out.push_back({name, prepare_pair(std::move(read.a), std::move(read.b), name, flags)});
    if (people != nullptr) people->push_back(recording.pair);
  }
  if (out.empty()) {
    throw InvalidArgument(
        fmt::format("{}: no hhi recording of action '{}' matches", root.string(), action));
  }
  return out;
}

void add_dual_train_flags(CLI::App* command, DualTrainFlags& flags) {
  command->add_option("--states", flags.states,
                      "hidden states N (default: chosen among 8 and 16 on the training pairs)");
  auto* energy = command->add_option("--energy", flags.energy,
                                     "keep the fewest PCA dimensions holding this energy share");
  command->add_option("--dims", flags.dims, "keep exactly this many PCA dimensions (default 7)")
      ->excludes(energy);
  command->add_option("--seed", flags.seed, "seed of every random choice")->capture_default_str();
  command
      ->add_option("--frame", flags.frame,
                   "model coordinates: room, or B relative to A's body at each frame (default: "
                   "chosen on the training pairs)")
      ->check(CLI::IsMember({"room", "relative"}));
  command->add_option(
      "--heading-frames", flags.heading_frames,
      "relative frame: A's heading is its mean facing over this many frames (causal; default "
      "the whole input so far)");
  command
      ->add_option("--transition-floor", flags.transition_floor,
                   "raise every transition probability to at least this after each EM step")
      ->capture_default_str();
  command->add_option("--covariance", flags.covariance, "state covariance (default diag)")
      ->check(CLI::IsMember({"full", "diag"}));
  command->add_option("--iterations", flags.iterations, "Baum–Welch iteration cap")
      ->capture_default_str();
  command
      ->add_option("--tol", flags.tolerance,
                   "stop when log-likelihood gains less than this per frame")
      ->capture_default_str();
  command->add_flag("--separate-eigenspaces", flags.separate_eigenspaces,
                    "one eigenspace for A and one for B instead of one pooled");
  command
      ->add_option("--synthesis", flags.synthesis,
                   "how B is made: neighbours (mean of B over A's nearest training frames), "
                   "trellis (the thesis) or blend (their mean); default: chosen on the training "
                   "pairs")
      ->check(CLI::IsMember({"neighbours", "trellis", "blend"}));
  command->add_option("--neighbours", flags.neighbours,
                      "neighbours: how many training frames to average (default: chosen among "
                      "1, 5, 20, 80)");
  command->add_option("--lag", flags.lag_seconds,
                      "neighbours: also compare A's pose this many seconds earlier (default: "
                      "chosen among 0 and 1)");
  command
      ->add_option("--turned-copies", flags.turned_copies,
                   "room frame: also train on copies of the pairs turned half a circle about "
                   "their midpoint, so a person standing on the other side of the room is "
                   "answered from there: missing (where no training pair stands that way), all "
                   "or none")
      ->check(CLI::IsMember({"none", "missing", "all"}))
      ->capture_default_str();
  command
      ->add_option("--threads", flags.threads,
                   "threads of the inner validation (0 = all cores; the choice does not "
                   "change)")
      ->capture_default_str();
}

ResponseChoiceOptions to_choice_options(const DualTrainFlags& flags,
                                        std::vector<std::string>& problems) {
  if (!problems.empty()) return ResponseChoiceOptions{};
  ResponseChoiceRequest r;
  r.states = flags.states;
  if (flags.frame) r.frame = parse_response_frame(*flags.frame);
  r.heading_frames = flags.heading_frames;
  if (flags.covariance)
    r.covariance = *flags.covariance == "full" ? CovarianceType::Full : CovarianceType::Diagonal;
  r.dims = flags.dims;
  r.energy = flags.energy;
  if (flags.synthesis) r.synthesis = parse_synthesis_kind(*flags.synthesis);
  r.neighbours = flags.neighbours;
  r.lag_seconds = flags.lag_seconds;
  r.turned_copies = parse_turned_copies(flags.turned_copies);
  r.separate_eigenspaces = flags.separate_eigenspaces;
  r.transition_floor = flags.transition_floor;
  r.iterations = flags.iterations;
  r.tolerance = flags.tolerance;
  r.seed = flags.seed;
  r.threads = flags.threads;
  try {
    return to_choice_options(r);
  } catch (const InvalidArgument& e) {
    problems.push_back(with_flag_names(e.what(), {{"states", "--states"},
                                                  {"heading_frames", "--heading-frames"},
                                                  {"dims", "--dims"},
                                                  {"energy", "--energy"},
                                                  {"neighbour counts", "--neighbours"},
                                                  {"lags", "--lag"},
                                                  {"threads", "--threads"},
                                                  {"max_iterations", "--iterations"},
                                                  {"tolerance", "--tol"},
                                                  {"transition_floor", "--transition-floor"}}));
    return ResponseChoiceOptions{};
  }
}

ResponseChoice choose_response_reporting(const std::vector<NamedPair>& pairs,
                                         const std::vector<int>& groups,
                                         const ResponseChoiceOptions& options) {
  ProgressBar bar("choosing the response model on the training pairs", 100);
  ResponseChoice choice =
      choose_response_model(pairs, groups, options, [&bar](std::size_t done, std::size_t total) {
        bar.update(static_cast<long>(100 * done / std::max<std::size_t>(1, total)));
      });
  bar.finish();
  for (const auto& event : choice.report.baum_welch.events) warn(event);
  for (const auto& w : choice.report.warnings) warn(w);
  return choice;
}

nlohmann::json choice_json(const DualHmm& model) {
  return {{"response", model.parts().response}, {"selection", model.parts().selection}};
}

void add_response_flags(CLI::App* command, ResponseFlags& flags, bool with_decoder,
                        bool with_synthesis) {
  if (with_decoder) {
    command->add_option("--decoder", flags.decoder, "state decoder (default: the model's, online)")
        ->check(CLI::IsMember({"standard", "windowed", "online"}));
    command->add_option("--latency-cap", flags.latency_cap,
                        "online: emit the current best state after this many frames");
  }
  command->add_option("--window", flags.window, "windowed Viterbi's window T (≥ 2; default 10)");
  command
      ->add_option("--window-start", flags.window_start,
                   "windowed: first state (n+1)/2 as the thesis, or from the model's π (default)")
      ->check(CLI::IsMember({"middle", "prior"}));
  if (with_synthesis) {
    command
        ->add_option("--synthesis", flags.synthesis,
                     "override the model's: neighbours (mean of B over A's nearest training "
                     "frames) or trellis (the thesis)")
        ->check(CLI::IsMember({"neighbours", "trellis", "blend"}));
    command->add_option("--neighbours", flags.neighbours,
                        "neighbours: training frames to average (default: the model's)");
    command->add_option("--lag-frames", flags.lag_frames,
                        "neighbours: also compare A's pose this many frames earlier");
    command->add_option("--within-state", flags.within_state,
                        "neighbours: search the decoded state's cluster only (true/false)");
  }
  command
      ->add_option("--trellis", flags.trellis,
                   "training-frame choice: the thesis's rule, or the shortest path (dp)")
      ->check(CLI::IsMember({"thesis", "dp"}));
  command->add_option("--trellis-weight", flags.trellis_weight, "dp: smoothness weight w ≥ 0");
  command->add_option("--smooth", flags.smoothing,
                      "moving-average weights, e.g. 1,2,3,2,1 (default); 0 or none: no smoothing");
  command->add_flag("--causal-smooth", flags.causal_smoothing,
                    "smooth with past frames only (no look-ahead)");
}

ResponseOptions to_options(const ResponseFlags& flags, ResponseOptions options,
                           std::vector<std::string>& problems) {
  const std::size_t before = problems.size();
  const ResponseOverrides overrides = parse_response_overrides(flags, problems);
  if (problems.size() > before) return options;
  try {
    return with_overrides(std::move(options), overrides);
  } catch (const InvalidArgument& e) {
    problems.push_back(
        with_flag_names(e.what(), {{"decoder: window T", "--window"},
                                   {"decoder: latency cap", "--latency-cap"},
                                   {"neighbours: k", "--neighbours"},
                                   {"neighbours: lag_frames", "--lag-frames"},
                                   {"trellis: smoothness weight", "--trellis-weight"},
                                   {"smoothing: weights", "--smooth"}}));
  }
  return options;
}

void throw_if_problems(const std::vector<std::string>& problems) {
  if (!problems.empty()) throw InvalidArgument(fmt::format("{}", fmt::join(problems, "; ")));
}

}  // namespace duet::cli
