// Trellis synthesis (thesis §6.3.3–6.3.4): column t holds the training pairs
// of the decoded state Q_t; one training frame of B is chosen per input frame, by the thesis's
// rule (eqs. 6.3.11–6.3.13 with Σ⁻¹, the fix) or by a true shortest path (beyond).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "duet/model/dual_hmm.hpp"

namespace duet {

/// Thesis: E(C_t^j) = [Σ_i D_B(C_{t−1}^i, C_t^j)] × D_A(b_a^j, input_t) (t = 1: D_A alone), and
/// frame t takes the item of least E — the rule needs only columns t − 1 and t, so it is causal
/// and offline alike. ShortestPath: the path minimising Σ_t D_A(b_a^{j_t}, input_t) +
/// w · D_B(prev(C_{t−1}^{j_{t−1}}), C_t^{j_t}), found offline by dynamic programming over i; its
/// causal version (streaming decoders) is greedy: each frame takes the item minimising the same
/// step cost given the item already emitted for the frame before.
/// D_A and D_B are squared Mahalanobis distances under Σ_A and Σ_B of state Q_t. prev(C) is C's
/// successor in its training recording when `follow_training_order` (so a chain of consecutive
/// training frames costs nothing in smoothness), else C itself (the literal cost).
enum class TrellisRule { Thesis, ShortestPath };
/// "thesis" | "dp"; InvalidArgument otherwise.
TrellisRule parse_trellis_rule(const std::string& name);
std::string to_string(TrellisRule rule);

struct TrellisOptions {
  TrellisRule rule = TrellisRule::ShortestPath;
  double smoothness_weight = 1.0;  ///< w ≥ 0 (ShortestPath)
  bool follow_training_order = true;

  /// Every problem: smoothness weight ≥ 0 ("smoothness weight must be ≥ 0, got -1").
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "trellis: …" listing every problem.
  void validate() const;
};

/// Chooses training frames causally, one per decided frame. Holds whitened copies of every
/// state's cluster (precomputed once) so a step costs O((r + p) k²) for the thesis's rule and
/// O(r p k) for the shortest path's step.
class CausalTrellis {
 public:
  /// The model must outlive the trellis. Throws InvalidArgument (options).
  CausalTrellis(const DualHmm& model, TrellisOptions options);

  /// The training frame (row of the model's training matrices) chosen for the next frame,
  /// decoded as `state`, whose input in A's eigenspace is `a_reduced` (k_A).
  Eigen::Index push(int state, const Eigen::Ref<const Eigen::VectorXd>& a_reduced);

  /// Offline path over a whole decoded sequence: the thesis's rule is the causal rule; the
  /// shortest path is solved exactly by DP with back-tracking. `a_reduced` is T × k_A.
  std::vector<Eigen::Index> solve(const Eigen::Ref<const Eigen::VectorXi>& states,
                                  const Eigen::Ref<const Eigen::MatrixXd>& a_reduced);

 private:
  struct Column {
    std::vector<Eigen::Index> items;  // training frames
    Eigen::MatrixXd a_white;          // k_A × p: L_A⁻¹ b_a^j
    Eigen::MatrixXd b_white;          // k_B × p: L_B⁻¹ C^j
    Eigen::VectorXd b_white_norm2;    // p
  };
  // D_A(b_a^j, input) for every item j of `state`.
  void input_costs(int state, const Eigen::Ref<const Eigen::VectorXd>& a_reduced,
                   Eigen::VectorXd& out) const;
  // D_B(prev(item_i), C^j) under state's Σ_B: r × p, for previous items `previous`.
  void smoothness_costs(const std::vector<Eigen::Index>& previous, int state,
                        Eigen::MatrixXd& out) const;

  const DualHmm* model_;
  TrellisOptions options_;
  std::vector<Column> columns_;
  // Causal state: the previous column's state and the item emitted there.
  std::optional<int> previous_state_;
  Eigen::Index previous_item_ = -1;
  Eigen::VectorXd scratch_a_;
  Eigen::MatrixXd scratch_d_;
};

}  // namespace duet
