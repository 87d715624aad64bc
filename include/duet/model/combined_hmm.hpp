// The combined HMM (thesis §7.3–7.4; docs/model.md §Combined HMM): one Gaussian HMM per part of a
// split motion (state counts given or chosen by BIC), joined block-diagonally with concatenated
// initial probabilities, off-block transitions started at ε (a fix to the thesis), then Baum–Welch
// on A and π only.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "duet/model/gaussian_hmm.hpp"
#include "duet/model/motion_model.hpp"

namespace duet {

/// Frames [begin, end) of a sequence (0-based, end exclusive).
struct FrameRange {
  Eigen::Index begin = 0;
  Eigen::Index end = 0;
  Eigen::Index size() const { return end - begin; }
};

/// The parts of a sequence of `frames` frames cut at `splits` (increasing, each in (0, frames)):
/// [0, s_1), [s_1, s_2), …, [s_k, frames). InvalidArgument naming the first bad split.
std::vector<FrameRange> parts_between(const std::vector<Eigen::Index>& splits, Eigen::Index frames);

/// Options of CombinedHmm::train. `states_per_part`: one count per part (thesis: 15, 11, 19, 5,
/// 5); empty: each part's count is chosen by BIC over [bic_min_states, bic_max_states] (clipped
/// to the part's frame count). `part` trains each part's HMM (its `states` is replaced).
/// `epsilon` is the starting value of every off-block transition and the floor mixed into π
/// (0 < ε < 1; Baum–Welch cannot grow a zero). `joint` runs the final Baum–Welch on the whole
/// sequences; its update_emissions is forced to false.
struct CombinedHmmOptions {
  std::vector<int> states_per_part;
  int bic_min_states = 2;
  int bic_max_states = 20;
  double epsilon = 1e-3;
  GaussianHmmOptions part;
  BaumWelchOptions joint;

  /// Every problem: each of states_per_part ≥ 1 ("part 2 must have ≥ 1 state, got 0"), the BIC
  /// range 1 ≤ min ≤ max when it is used, epsilon in (0, 1), and those of `part` (its `states`
  /// aside) and `joint`, prefixed "part: " and "joint: ".
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "combined HMM: …" listing every problem.
  void validate() const;
};

/// What each part contributed: its states occupy [first_state, first_state + states) of the
/// combined model; `frames` it was trained on (over all sequences); `bic` (states, BIC) for each
/// candidate when chosen by BIC (BIC = −2 log L + p log N, smaller is better).
struct CombinedPart {
  Eigen::Index first_state = 0;
  Eigen::Index states = 0;
  Eigen::Index frames = 0;
  std::vector<std::pair<int, double>> bic;
  std::vector<double> log_likelihood;  ///< the part's own Baum–Welch history
};

struct CombinedHmmReport {
  std::vector<CombinedPart> parts;
  BaumWelchReport joint;  ///< the final Baum–Welch (transitions and π only)
  std::vector<std::string> events;
};

/// Invariants: `hmm()` is a valid GaussianHmm whose states are the parts' states in part order;
/// A(i, j) for i, j in different parts started at ε / (row sum) and was then re-estimated; the
/// Gaussians are exactly (bit for bit) those of the parts' HMMs.
class CombinedHmm {
 public:
  CombinedHmm() = default;

  /// Block-diagonal join (thesis eqs. 7.4.3–7.4.4 with the ε fix): A^u has A_k on its diagonal
  /// blocks and ε elsewhere, each row renormalised; π^u = (π_1, …, π_K) / K mixed with ε
  /// (π_i + ε) / (1 + n ε). Gaussians concatenated; all parts must have the same dims and
  /// covariance type (InvalidArgument otherwise).
  static CombinedHmm join(const std::vector<GaussianHmm>& parts, double epsilon);

  /// Trains part k's HMM on the k-th part of every sequence (the sequences cut at the same
  /// `splits`), joins them and re-estimates A and π on the whole sequences. Every sequence must be
  /// longer than the last split. Throws InvalidArgument (options, splits, part count ≠
  /// states_per_part), NumericalError (a part with fewer frames than states, non-finite frames).
  static CombinedHmm train(const std::vector<Eigen::MatrixXd>& sequences,
                           const std::vector<Eigen::Index>& splits,
                           const CombinedHmmOptions& options, CombinedHmmReport* report = nullptr);

  /// Baum–Welch on A and π only from the current parameters (the Gaussians stay as they are).
  BaumWelchReport reestimate(const std::vector<Eigen::MatrixXd>& sequences,
                             BaumWelchOptions options);

  const GaussianHmm& hmm() const { return hmm_; }
  /// (first_state, states) of each part.
  const std::vector<std::pair<Eigen::Index, Eigen::Index>>& blocks() const { return blocks_; }
  /// Σ of A(i, j) over i in part `from`'s states and j in part `to`'s, divided by part `from`'s
  /// state count: the mean probability of leaving a state of `from` for a state of `to`.
  double block_transition(std::size_t from, std::size_t to) const;

  /// {"blocks": [[first, states], …]} — the metadata saved beside the MotionModel.
  nlohmann::json blocks_json() const;

 private:
  GaussianHmm hmm_;
  std::vector<std::pair<Eigen::Index, Eigen::Index>> blocks_;
};

/// BIC of a Gaussian HMM on `frames` frames with total log-likelihood `log_likelihood`:
/// −2 log L + p log N, p = (n − 1) + n (n − 1) + n (d + c), c = d (d + 1) / 2 for full and d for
/// diagonal covariances.
double hmm_bic(const GaussianHmm& hmm, double log_likelihood, Eigen::Index frames);

/// The combined HMM as a motion model of one person (what the tracker and `duet score` load):
/// one eigenspace fitted on every clip's frames pooled (so the parts' Gaussians share it), each
/// clip a sequence cut at `splits`, then CombinedHmm::train. `base` gives the pose frame and
/// the eigenspace options (its `hmm` is unused). The model's `training["combined"]` holds the
/// splits, the blocks and each part's states, frames and BIC values. Clips as for
/// train_motion_model (same points, same rate).
MotionModel train_combined_motion_model(const std::vector<MotionClip>& clips,
                                        const std::vector<Eigen::Index>& splits,
                                        const MotionModelOptions& base,
                                        const CombinedHmmOptions& options,
                                        CombinedHmmReport* report = nullptr);

}  // namespace duet
