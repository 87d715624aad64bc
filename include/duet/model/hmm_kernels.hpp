// The HMM kernels every model and decoder shares (thesis §4.3.3, the decoders of §6.3):
// forward–backward, posteriors γ, expected transition counts Σξ, log-likelihood and the Viterbi
// step, on log-probabilities only — the kernels never know what the emission is.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace duet {

// Conventions of every kernel below (n states, T frames):
//   log_pi   n      log π_i = log P(q_1 = i)
//   log_A    n × n  log A(i, j) = log P(q_{t+1} = j | q_t = i)   (rows sum to 1 in probability)
//   log_B    T × n  log_B(t, j) = log b_j(o_t), rows are frames
// Entries may be −∞ (impossible); NaN is a programmer error.

/// Scratch space of forward_backward, reusable across calls so that repeated training
/// iterations do not allocate (buffers only grow). Contents are private to the kernel: states
/// are padded to a multiple of 8 rows (zeros) for the vectorised loops, column t is frame t.
struct ForwardBackwardWorkspace {
  Eigen::MatrixXd log_transition;  // the log_A that `transition` was made from (reused if equal)
  Eigen::MatrixXd transition;      // padded A = exp(log_A)
  Eigen::MatrixXd transition_t;    // padded Aᵀ (row i of A contiguous, for the forward step)
  Eigen::MatrixXd emission;        // padded × T, b̃_t = exp(log_B(t, ·) − max_j log_B(t, j))
  Eigen::MatrixXd alpha;           // padded × T, scaled α̂_t (sums to 1)
  Eigen::MatrixXd beta;            // padded × T, scaled β̂_t (then γ_t, frames as columns)
  Eigen::MatrixXd counts;          // padded × n, Σ_t α̂_t v_{t+1}ᵀ before the product with A
  Eigen::VectorXd shift;           // T, max_j log_B(t, j)
  Eigen::VectorXd scale;           // T, c_t = Σ_j α̃_t(j)
};

/// What forward_backward returns for one sequence.
struct ForwardBackwardResult {
  /// log P(O | λ), natural log; −∞ when the sequence is impossible under the model.
  double log_likelihood = 0.0;
  /// log P(o_t | o_1 … o_{t−1}, λ) for each frame t (T values summing to log_likelihood).
  Eigen::VectorXd step_log_likelihood;
  /// γ_t(i) = P(q_t = i | O, λ): T × n, each row sums to 1. Empty when the caller gave
  /// forward_backward its own matrix for γ.
  Eigen::MatrixXd gamma;
  /// Σ_{t=1}^{T−1} ξ_t(i, j) = expected number of i → j transitions: n × n. Empty unless asked.
  Eigen::MatrixXd transition_counts;
  /// True when the scaled recursion underflowed and the log-space recursion was used instead.
  bool used_log_space = false;
};

/// Forward–backward on one sequence. Scaled recursions with dense matrix–vector products in
/// probability space (each frame's emissions shifted by their maximum), falling back to
/// per-element log-space recursions only when a scale factor underflows, so 10⁵-frame
/// sequences never underflow. Throws NumericalError when the sequence has probability zero.
void forward_backward(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                      const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                      const Eigen::Ref<const Eigen::MatrixXd>& log_B, bool transition_counts,
                      ForwardBackwardResult& result, ForwardBackwardWorkspace& workspace);
/// The same, writing γ into `gamma` (T × n; e.g. this sequence's rows of a matrix that stacks
/// many) instead of result.gamma, which is left empty: training then holds one copy of γ.
/// Throws DimensionError when `gamma` is not T × n.
void forward_backward(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                      const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                      const Eigen::Ref<const Eigen::MatrixXd>& log_B, bool transition_counts,
                      Eigen::Ref<Eigen::MatrixXd> gamma, ForwardBackwardResult& result,
                      ForwardBackwardWorkspace& workspace);
ForwardBackwardResult forward_backward(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                                       const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                                       const Eigen::Ref<const Eigen::MatrixXd>& log_B,
                                       bool transition_counts = true);

/// log P(O | λ) by the forward recursion alone (−∞ when impossible, never throws).
double log_likelihood(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                      const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                      const Eigen::Ref<const Eigen::MatrixXd>& log_B);
/// log α_t(i) = log P(o_1 … o_t, q_t = i | λ): T × n (textbook, unscaled meaning).
Eigen::MatrixXd forward_log_alpha(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                                  const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                                  const Eigen::Ref<const Eigen::MatrixXd>& log_B);
/// log β_t(i) = log P(o_{t+1} … o_T | q_t = i, λ): T × n, last row 0.
Eigen::MatrixXd backward_log_beta(const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                                  const Eigen::Ref<const Eigen::MatrixXd>& log_B);

/// One Viterbi step, shared by batch, windowed and online decoders:
///   delta_out(j) = max_i [delta_prev(i) + log_A(i, j)] + log_b_t(j),
///   backpointer_out(j) = the arg max i (the smallest i on ties).
/// delta_* are log scores (n); delta_out must not alias delta_prev.
void viterbi_step(const Eigen::Ref<const Eigen::VectorXd>& delta_prev,
                  const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                  const Eigen::Ref<const Eigen::VectorXd>& log_b_t,
                  Eigen::Ref<Eigen::VectorXd> delta_out,
                  Eigen::Ref<Eigen::VectorXi> backpointer_out);
/// The step without back-pointers (vectorised max only); batch Viterbi recovers the one
/// back-pointer it needs per frame with viterbi_backpointer while tracing back.
void viterbi_step_scores(const Eigen::Ref<const Eigen::VectorXd>& delta_prev,
                         const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                         const Eigen::Ref<const Eigen::VectorXd>& log_b_t,
                         Eigen::Ref<Eigen::VectorXd> delta_out);
/// arg max_i [delta_prev(i) + log_A(i, state)], smallest i on ties (same rule as viterbi_step).
Eigen::Index viterbi_backpointer(const Eigen::Ref<const Eigen::VectorXd>& delta_prev,
                                 const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                                 Eigen::Index state);

/// The most probable state path and its joint log-probability log P(O, Q* | λ).
struct ViterbiPath {
  Eigen::VectorXi states;  // T state indices in [0, n)
  double log_score = 0.0;  // −∞ when no path is possible (states then all 0)
};
/// Batch Viterbi over a whole sequence (ties: smallest state index at the last frame and in
/// every back-pointer). Memory T × n.
ViterbiPath viterbi(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                    const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                    const Eigen::Ref<const Eigen::MatrixXd>& log_B);

/// Straightforward textbook versions (per-element log-sum-exp / max loops, Rabiner 1989): the
/// log-space fallback of forward_backward and the baseline the benchmarks compare against.
namespace textbook {
ForwardBackwardResult forward_backward(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                                       const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                                       const Eigen::Ref<const Eigen::MatrixXd>& log_B,
                                       bool transition_counts = true);
ViterbiPath viterbi(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                    const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                    const Eigen::Ref<const Eigen::MatrixXd>& log_B);
}  // namespace textbook

}  // namespace duet
