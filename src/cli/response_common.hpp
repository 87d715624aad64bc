// What the response commands (`train dual`, `respond`, `eval respond`; docs/decode.md) share:
// reading (A, B) pairs (--fps, --drop-first, gap filling, equal lengths, hhi pairs with the leader
// as A), the dual-HMM training flags and the decoder / trellis / smoothing flags.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "duet/decode/evaluation.hpp"
#include "duet/model/dual_hmm.hpp"

namespace duet::cli {

/// `fps`: every clip is resampled to it. `first`: what is dropped from the start of every file
/// before anything else (default: an added rest pose at frame 0, as the CMU BVH files have).
struct PairReadFlags {
  MotionReadFlags read;
  double fps = 30.0;
  FirstFrameFlags first;
};
void add_pair_read_flags(CLI::App* command, PairReadFlags& flags);
/// Lists the problems of the flags (for the command's one InvalidArgument).
void check_pair_read_flags(const PairReadFlags& flags, std::vector<std::string>& problems);

/// prepare_motion_clip with the flags (first frames, gaps filled, resampled to --fps); the
/// warnings, naming `name`, printed.
MotionClip prepare_clip(MotionClip clip, const std::string& name, const PairReadFlags& flags);
/// Prepares both clips as one aligned pair (prepare_aligned_clips: an added rest pose in either
/// drops frame 0 of both) and cuts them to the shorter (with a warning when they differ).
TrainingPair prepare_pair(MotionClip a, MotionClip b, const std::string& name,
                          const PairReadFlags& flags);
/// Reads A_FILE and B_FILE (any supported format) as one pair.
TrainingPair read_pair_files(const std::string& a_path, const std::string& b_path,
                             const PairReadFlags& flags);

/// Every hhi recording of `action` under `root` whose pair of people passes `keep`, as named
/// pairs ("shaking/pair_2_rec_1"), the leader as A. Throws InvalidArgument when none match.
/// `people`, when given, receives each returned pair's pair of people (for cross-validation).
std::vector<NamedPair> read_hhi_pairs(const std::filesystem::path& root, const std::string& action,
                                      const std::function<bool(int pair)>& keep,
                                      const PairReadFlags& flags,
                                      std::vector<int>* people = nullptr);

/// The flags of dual-HMM training. Unset configuration flags (states, frame, covariance, dims,
/// energy, heading, synthesis, neighbours, lag) are chosen by inner validation on the training
/// pairs (choose_response_model); a flag given fixes that part of the choice.
struct DualTrainFlags {
  std::optional<int> states;
  std::optional<double> energy;
  std::optional<int> dims;
  std::uint64_t seed = 1;
  std::optional<std::string> frame;
  std::optional<std::string> covariance;
  int iterations = 50;
  double tolerance = 1e-5;
  bool separate_eigenspaces = false;
  std::optional<int> heading_frames;  // relative frame: A's heading averaged over this many
  // Least transition probability after each M-step. 0 is exact EM, whose zeros trap a new
  // repetition (on the CMU squats even λ_B's own Viterbi of the true B stayed in one state).
  double transition_floor = 0.0;
  std::optional<std::string> synthesis;
  std::optional<int> neighbours;
  std::optional<double> lag_seconds;
  std::string turned_copies = "missing";
  int threads = 0;
};
/// Adds --states, --energy | --dims, --seed, --frame, --heading-frames, --transition-floor,
/// --covariance, --iterations, --tol, --separate-eigenspaces, --synthesis, --neighbours, --lag,
/// --turned-copies, --threads.
void add_dual_train_flags(CLI::App* command, DualTrainFlags& flags);
/// The automatic choice narrowed by the flags given; appends what is wrong to `problems`.
ResponseChoiceOptions to_choice_options(const DualTrainFlags& flags,
                                        std::vector<std::string>& problems);
/// choose_response_model with a progress bar on standard error.
ResponseChoice choose_response_reporting(const std::vector<NamedPair>& pairs,
                                         const std::vector<int>& groups,
                                         const ResponseChoiceOptions& options);
/// The chosen configuration's fields for --json (chosen, candidates with inner scores, folds).
nlohmann::json choice_json(const DualHmm& model);

/// The flags of a response: each one given overrides the model's recorded setting. They are
/// the library's spelling of overrides (`smoothing`: --smooth's weights "1,2,3,2,1", or "0" /
/// "none" for no smoothing).
using ResponseFlags = ResponseOverrideText;
/// Adds --window, --window-start, --trellis, --trellis-weight, --smooth, --causal-smooth; when
/// `with_decoder`, --decoder and --latency-cap; when `with_synthesis`, --synthesis,
/// --neighbours, --lag-frames and --within-state (a command that trains takes the training
/// flags of those names instead).
void add_response_flags(CLI::App* command, ResponseFlags& flags, bool with_decoder,
                        bool with_synthesis = true);
/// `base` (the model's recorded settings) with every flag given applied; appends what is wrong
/// to `problems`.
ResponseOptions to_options(const ResponseFlags& flags, ResponseOptions base,
                           std::vector<std::string>& problems);

/// Throws one InvalidArgument listing every problem, if there are any.
void throw_if_problems(const std::vector<std::string>& problems);

}  // namespace duet::cli
