#include "response_common.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "duet/io/clip_ops.hpp"
#include "duet/io/clip_preparation.hpp"
#include "duet/io/error.hpp"
#include "duet/io/hhi.hpp"
#include "duet/io/pose_csv.hpp"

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

void add_dual_train_flags(CLI::App* command, DualTrainFlags& flags, bool states_required) {
  auto* states = command->add_option("--states", flags.states, "hidden states N");
  if (states_required) {
    states->required();
  } else {
    flags.states = 12;
    states->capture_default_str();
  }
  auto* energy = command
                     ->add_option("--energy", flags.energy,
                                  "keep the fewest PCA dimensions holding this energy share")
                     ->capture_default_str();
  command->add_option("--dims", flags.dims, "keep exactly this many PCA dimensions")
      ->excludes(energy);
  command->add_option("--seed", flags.seed, "seed of every random choice")->capture_default_str();
  command
      ->add_option("--frame", flags.frame,
                   "model coordinates: room, or B relative to A's body at each frame")
      ->check(CLI::IsMember({"room", "relative"}))
      ->capture_default_str();
  command
      ->add_option("--heading-frames", flags.heading_frames,
                   "relative frame: A's heading is its mean facing over this many frames (causal)")
      ->capture_default_str();
  command
      ->add_option("--transition-floor", flags.transition_floor,
                   "raise every transition probability to at least this after each EM step")
      ->capture_default_str();
  command->add_option("--covariance", flags.covariance, "state covariance")
      ->check(CLI::IsMember({"full", "diag"}))
      ->capture_default_str();
  command->add_option("--iterations", flags.iterations, "Baum–Welch iteration cap")
      ->capture_default_str();
  command
      ->add_option("--tol", flags.tolerance,
                   "stop when log-likelihood gains less than this per frame")
      ->capture_default_str();
  command->add_flag("--separate-eigenspaces", flags.separate_eigenspaces,
                    "one eigenspace for A and one for B instead of one pooled");
}

DualHmmOptions to_options(const DualTrainFlags& flags, std::vector<std::string>& problems) {
  if (flags.states < 1)
    problems.push_back(fmt::format("--states must be ≥ 1, got {}", flags.states));
  if (!(flags.energy > 0.0 && flags.energy <= 1.0)) {
    problems.push_back(fmt::format("--energy must be in (0, 1], got {}", flags.energy));
  }
  if (flags.dims < 0) problems.push_back(fmt::format("--dims must be ≥ 1, got {}", flags.dims));
  if (flags.iterations < 1) {
    problems.push_back(fmt::format("--iterations must be ≥ 1, got {}", flags.iterations));
  }
  if (flags.heading_frames < 1) {
    problems.push_back(fmt::format("--heading-frames must be ≥ 1, got {}", flags.heading_frames));
  }
  if (!(flags.transition_floor >= 0.0 && flags.transition_floor < 1.0)) {
    problems.push_back(
        fmt::format("--transition-floor must be in [0, 1), got {}", flags.transition_floor));
  }
  if (!(flags.tolerance >= 0.0)) {
    problems.push_back(fmt::format("--tol must be ≥ 0, got {}", flags.tolerance));
  }
  DualHmmOptions options;
  options.hmm.states = flags.states;
  options.hmm.covariance =
      flags.covariance == "diag" ? CovarianceType::Diagonal : CovarianceType::Full;
  options.hmm.baum_welch.max_iterations = flags.iterations;
  options.hmm.baum_welch.tolerance = flags.tolerance;
  options.hmm.baum_welch.transition_floor = flags.transition_floor;
  options.hmm.baum_welch.seed = flags.seed;
  options.eigenspace.energy = flags.energy;
  if (flags.dims > 0) options.eigenspace.dims = flags.dims;
  options.pooled_eigenspace = !flags.separate_eigenspaces;
  options.frame = parse_response_frame(flags.frame);
  options.body_frame.heading_frames = flags.heading_frames;
  return options;
}

DualHmm train_dual_reporting(const std::vector<TrainingPair>& pairs, const DualHmmOptions& options,
                             DualHmmReport& report) {
  DualHmmOptions with_progress = options;
  ProgressBar bar("training dual HMM", options.hmm.baum_welch.max_iterations);
  with_progress.hmm.baum_welch.progress = [&bar](const BaumWelchProgress& p) {
    bar.update(p.iteration);
  };
  DualHmm model = DualHmm::train(pairs, with_progress, &report);
  bar.finish();
  for (const auto& event : report.baum_welch.events) warn(event);
  for (const auto& w : report.warnings) warn(w);
  return model;
}

void add_response_flags(CLI::App* command, ResponseFlags& flags, bool with_decoder) {
  if (with_decoder) {
    command->add_option("--decoder", flags.decoder, "state decoder")
        ->check(CLI::IsMember({"standard", "windowed", "online"}))
        ->capture_default_str();
    command->add_option("--latency-cap", flags.latency_cap,
                        "online: emit the current best state after this many frames");
  }
  command->add_option("--window", flags.window, "windowed Viterbi's window T (≥ 2)")
      ->capture_default_str();
  command
      ->add_option("--window-start", flags.window_start,
                   "windowed: first state (n+1)/2 as the thesis, or from the model's π")
      ->check(CLI::IsMember({"middle", "prior"}))
      ->capture_default_str();
  command
      ->add_option("--trellis", flags.trellis,
                   "training-frame choice: the thesis's rule, or the shortest path (dp)")
      ->check(CLI::IsMember({"thesis", "dp"}))
      ->capture_default_str();
  command->add_option("--trellis-weight", flags.trellis_weight, "dp: smoothness weight w ≥ 0")
      ->capture_default_str();
  command
      ->add_option("--smooth", flags.smooth,
                   "moving-average weights, e.g. 1,2,3,2,1; 0 or none: no smoothing")
      ->capture_default_str();
  command->add_flag("--causal-smooth", flags.causal_smooth,
                    "smooth with past frames only (no look-ahead)");
}

namespace {
std::vector<double> parse_weights(const std::string& text, std::vector<std::string>& problems) {
  if (text == "0" || text == "none") return {1.0};
  std::vector<double> weights;
  for (const auto field : text_table::split_fields(text, ',')) {
    double w = 0.0;
    if (!text_table::parse_double(field, w)) {
      problems.push_back(fmt::format("--smooth: '{}' is not a number (in '{}')", field, text));
      return {1.0};
    }
    weights.push_back(w);
  }
  return weights;
}
}  // namespace

ResponseOptions to_options(const ResponseFlags& flags, std::vector<std::string>& problems) {
  ResponseOptions options;
  options.decoder.kind = parse_decoder_kind(flags.decoder);
  options.decoder.window = flags.window;
  options.decoder.window_start =
      flags.window_start == "prior" ? WindowStart::ModelPrior : WindowStart::Middle;
  if (flags.latency_cap >= 0) options.decoder.latency_cap = flags.latency_cap;
  options.trellis.rule = parse_trellis_rule(flags.trellis);
  options.trellis.smoothness_weight = flags.trellis_weight;
  options.smoothing.weights = parse_weights(flags.smooth, problems);
  options.smoothing.causal = flags.causal_smooth;
  try {
    validate(options);
  } catch (const InvalidArgument& e) {
    problems.emplace_back(e.what());
  }
  return options;
}

void throw_if_problems(const std::vector<std::string>& problems) {
  if (!problems.empty()) throw InvalidArgument(fmt::format("{}", fmt::join(problems, "; ")));
}

}  // namespace duet::cli
