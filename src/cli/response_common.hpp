// What the response commands (`train dual`, `respond`, `eval respond`; SPEC §6) share: reading
// (A, B) pairs (--fps, --drop-first, gap filling, equal lengths, hhi pairs with the leader as A),
// the dual-HMM training flags and the decoder / trellis / smoothing flags.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <functional>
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

/// The flags of dual-HMM training. `dims` 0: chosen by `energy`.
struct DualTrainFlags {
  int states = 0;
  double energy = 0.90;
  int dims = 0;
  std::uint64_t seed = 1;
  std::string frame = "room";  // measured better on hhi shaking and parachute (eval-respond.sh)
  std::string covariance = "full";
  int iterations = 50;
  double tolerance = 1e-5;
  bool separate_eigenspaces = false;
  int heading_frames = 1;  // relative frame: A's heading averaged over this many frames
  // Least transition probability after each M-step. 0 is exact EM, whose zeros trap a new
  // repetition (on the CMU squats even λ_B's own Viterbi of the true B stayed in one state).
  double transition_floor = 0.0;
};
/// Adds --states (required when `states_required`), --energy | --dims, --seed, --frame,
/// --heading-frames, --transition-floor, --covariance, --iterations, --tol,
/// --separate-eigenspaces.
void add_dual_train_flags(CLI::App* command, DualTrainFlags& flags, bool states_required);
/// The library options; appends what is wrong to `problems`.
DualHmmOptions to_options(const DualTrainFlags& flags, std::vector<std::string>& problems);
/// DualHmm::train with a progress bar on standard error; warnings printed.
DualHmm train_dual_reporting(const std::vector<TrainingPair>& pairs, const DualHmmOptions& options,
                             DualHmmReport& report);

/// The flags of a response. `smooth`: weights "1,2,3,2,1", or "0" / "none" for no smoothing.
struct ResponseFlags {
  std::string decoder = "online";
  int window = 10;
  std::string window_start = "prior";
  int latency_cap = -1;  // < 0: none
  std::string trellis = "dp";
  double trellis_weight = 1.0;
  std::string smooth = "1,2,3,2,1";
  bool causal_smooth = false;
};
/// Adds --window, --window-start, --trellis, --trellis-weight, --smooth, --causal-smooth and,
/// when `with_decoder`, --decoder and --latency-cap.
void add_response_flags(CLI::App* command, ResponseFlags& flags, bool with_decoder);
/// The library options; appends what is wrong to `problems`.
ResponseOptions to_options(const ResponseFlags& flags, std::vector<std::string>& problems);

/// Throws one InvalidArgument listing every problem, if there are any.
void throw_if_problems(const std::vector<std::string>& problems);

}  // namespace duet::cli
