#include "duet/model/hmm_kernels.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "duet/io/error.hpp"
#include "duet/model/log_space.hpp"
#include "forward_backward_batch.hpp"
#include "simd_kernels.hpp"

namespace duet {
namespace {

// Below this a scale factor c_t has lost too many digits to be trusted (and 1/c_t could
// overflow β̂); the log-space recursion takes over.
constexpr double kSmallestScale = 1e-280;

void check_shapes(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                  const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                  const Eigen::Ref<const Eigen::MatrixXd>& log_B) {
  const Eigen::Index n = log_pi.size();
  if (log_A.rows() != n || log_A.cols() != n) {
    throw DimensionError("HMM transition matrix size", n, log_A.rows());
  }
  if (log_B.cols() != n) throw DimensionError("HMM emission columns (states)", n, log_B.cols());
}

// States padded to a multiple of 8 for the vectorised kernels (pad rows and columns are zero).
Eigen::Index padded(Eigen::Index n) { return (n + 7) / 8 * 8; }

// Grows `m` to rows × at least `cols` without shrinking, so sequences of different lengths reuse
// one buffer (kernels use leftCols(T)).
void ensure(Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols) {
  if (m.rows() != rows || m.cols() < cols) m.resize(rows, cols);
}

// The padded A and Aᵀ of log_A in `ws`. Training calls this once per group of sequences with
// the same log_A: comparing costs far less than the n² exponentials.
void prepare_transition(const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                        ForwardBackwardWorkspace& ws) {
  const Eigen::Index n = log_A.rows();
  const Eigen::Index np = padded(n);
  if (ws.log_transition.rows() != n || ws.log_transition.cols() != n ||
      ws.log_transition != log_A) {
    ws.log_transition = log_A;
    ws.transition.setZero(np, np);
    ws.transition.topLeftCorner(n, n) = log_A.array().exp();
    ws.transition_t = ws.transition.transpose();
  }
}

// One sequence of a lock-step pass: its log-emissions, its buffers, and whether the scaled
// recursion still holds for it.
struct Lane {
  Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> log_B;
  ForwardBackwardWorkspace* ws;
  bool scaled = true;  // false once a scale factor underflowed: the log-space recursion takes over
  Eigen::Index frames() const { return log_B.rows(); }
};

Lane lane_of(const Eigen::Ref<const Eigen::MatrixXd>& log_B, ForwardBackwardWorkspace& ws) {
  return Lane{{log_B.data(), log_B.rows(), log_B.cols(), Eigen::OuterStride<>(log_B.outerStride())},
              &ws};
}

// Pointers of the sequences one lock-step frame works on, reused across frames.
struct StepPointers {
  std::vector<Lane*> lanes;
  std::vector<const double*> x, e;
  std::vector<double*> y;
  std::vector<double> sums;
  void clear() {
    lanes.clear();
    x.clear();
    e.clear();
    y.clear();
  }
};

// Scaled forward recursion (Rabiner 1989 §V.A) in probability space, every lane in lock step:
// α̂_t sums to 1 and log P(o_t | o_<t) = log c_t + shift_t. A lane stops (scaled = false) when a
// scale factor underflows or a frame is impossible under every state.
void scaled_forward(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                    const Eigen::MatrixXd& transition_t, std::span<Lane> lanes) {
  const Eigen::Index n = log_pi.size();
  const Eigen::Index np = padded(n);
  Eigen::Index longest = 0;
  for (Lane& lane : lanes) {
    ForwardBackwardWorkspace& ws = *lane.ws;
    const Eigen::Index T = lane.frames();
    ws.shift.resize(T);
    simd::row_max(lane.log_B.data(), T, n, lane.log_B.outerStride(), ws.shift.data());
    if (!ws.shift.allFinite()) {
      lane.scaled = false;
      continue;
    }
    // Frames become columns (contiguous states) for the recursions; pad rows stay zero.
    ensure(ws.emission, np, T);
    simd::exp_shifted_transposed(lane.log_B.data(), T, n, lane.log_B.outerStride(), ws.shift.data(),
                                 ws.emission.data(), np);
    if (np > n) ws.emission.bottomLeftCorner(np - n, T).setZero();
    ensure(ws.alpha, np, T);
    ws.scale.resize(T);
    Eigen::Map<Eigen::VectorXd> a(ws.alpha.data(), np);
    a.setZero();
    a.head(n) = log_pi.array().exp() * ws.emission.col(0).head(n).array();
    const double c = a.sum();
    if (!(c > kSmallestScale) || !std::isfinite(c)) {
      lane.scaled = false;
      continue;
    }
    ws.scale(0) = c;
    a *= 1.0 / c;
    longest = std::max(longest, T);
  }
  StepPointers step;
  for (Eigen::Index t = 1; t < longest; ++t) {
    step.clear();
    for (Lane& lane : lanes) {
      if (!lane.scaled || t >= lane.frames()) continue;
      double* alpha = lane.ws->alpha.data();
      step.lanes.push_back(&lane);
      step.x.push_back(alpha + (t - 1) * np);
      step.e.push_back(lane.ws->emission.data() + t * np);
      step.y.push_back(alpha + t * np);
    }
    if (step.lanes.empty()) break;
    step.sums.resize(step.lanes.size());
    // α̃_t = (Aᵀ α̂_{t−1}) ∘ b̃_t: the columns of Aᵀ are the rows of A, so the product is a sum
    // of contiguous columns, one pass over Aᵀ for every lane.
    simd::matvec_batch(transition_t.data(), np, n, np, static_cast<Eigen::Index>(step.lanes.size()),
                       step.x.data(), step.e.data(), step.y.data(), step.sums.data());
    for (std::size_t l = 0; l < step.lanes.size(); ++l) {
      Lane& lane = *step.lanes[l];
      const double c = step.sums[l];
      if (!(c > kSmallestScale) || !std::isfinite(c)) {
        lane.scaled = false;
        continue;
      }
      lane.ws->scale(t) = c;
      Eigen::Map<Eigen::VectorXd>(step.y[l], np) *= 1.0 / c;
    }
  }
}

// Scaled backward recursion with the forward pass's scale factors, every lane in lock step
// (aligned at their last frames). Overwrites ws.emission column t with v_t = b̃_t ∘ β̂_t / c_t,
// the vector both β̂_{t−1} = A v_t and Σξ need.
void scaled_backward(const Eigen::MatrixXd& transition, Eigen::Index n, std::span<Lane> lanes) {
  const Eigen::Index np = padded(n);
  Eigen::Index longest = 0;
  for (Lane& lane : lanes) {
    if (!lane.scaled) continue;
    ForwardBackwardWorkspace& ws = *lane.ws;
    const Eigen::Index T = lane.frames();
    ensure(ws.beta, np, T);
    ws.beta.col(T - 1).setZero();
    ws.beta.col(T - 1).head(n).setOnes();
    longest = std::max(longest, T);
  }
  StepPointers step;
  for (Eigen::Index back = 1; back < longest; ++back) {
    step.clear();
    for (Lane& lane : lanes) {
      const Eigen::Index t = lane.frames() - back;  // β̂_{t−1} from frame t
      if (!lane.scaled || t < 1) continue;
      ForwardBackwardWorkspace& ws = *lane.ws;
      double* v = ws.emission.data() + t * np;
      double* beta = ws.beta.data();
      Eigen::Map<Eigen::VectorXd>(v, np).array() *=
          Eigen::Map<const Eigen::VectorXd>(beta + t * np, np).array() * (1.0 / ws.scale(t));
      step.lanes.push_back(&lane);
      step.x.push_back(v);
      step.y.push_back(beta + (t - 1) * np);
    }
    if (step.lanes.empty()) break;
    simd::matvec_batch(transition.data(), np, n, np, static_cast<Eigen::Index>(step.lanes.size()),
                       step.x.data(), nullptr, step.y.data(), nullptr);
  }
  // β̂ ≥ 0, so its sum is finite exactly when every entry is (and this is vectorised).
  for (Lane& lane : lanes) {
    if (lane.scaled) lane.scaled = std::isfinite(lane.ws->beta.leftCols(lane.frames()).sum());
  }
}

// One lane through the scaled forward recursion alone (the transition prepared here).
bool scaled_forward_one(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                        const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                        const Eigen::Ref<const Eigen::MatrixXd>& log_B,
                        ForwardBackwardWorkspace& ws) {
  prepare_transition(log_A, ws);
  Lane lane = lane_of(log_B, ws);
  scaled_forward(log_pi, ws.transition_t, std::span<Lane>(&lane, 1));
  return lane.scaled;
}

Eigen::MatrixXd textbook_log_alpha(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                                   const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                                   const Eigen::Ref<const Eigen::MatrixXd>& log_B) {
  const Eigen::Index T = log_B.rows();
  const Eigen::Index n = log_pi.size();
  Eigen::MatrixXd log_alpha(T, n);
  for (Eigen::Index j = 0; j < n; ++j) log_alpha(0, j) = log_pi(j) + log_B(0, j);
  for (Eigen::Index t = 1; t < T; ++t) {
    for (Eigen::Index j = 0; j < n; ++j) {
      double sum = kLogZero;
      for (Eigen::Index i = 0; i < n; ++i) sum = log_add(sum, log_alpha(t - 1, i) + log_A(i, j));
      log_alpha(t, j) = sum + log_B(t, j);
    }
  }
  return log_alpha;
}

Eigen::MatrixXd textbook_log_beta(const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                                  const Eigen::Ref<const Eigen::MatrixXd>& log_B) {
  const Eigen::Index T = log_B.rows();
  const Eigen::Index n = log_A.rows();
  Eigen::MatrixXd log_beta(T, n);
  log_beta.row(T - 1).setZero();
  for (Eigen::Index t = T - 2; t >= 0; --t) {
    for (Eigen::Index i = 0; i < n; ++i) {
      double sum = kLogZero;
      for (Eigen::Index j = 0; j < n; ++j) {
        sum = log_add(sum, log_A(i, j) + log_B(t + 1, j) + log_beta(t + 1, j));
      }
      log_beta(t, i) = sum;
    }
  }
  return log_beta;
}

double last_row_log_sum(const Eigen::MatrixXd& log_alpha) {
  double total = kLogZero;
  for (Eigen::Index j = 0; j < log_alpha.cols(); ++j) {
    total = log_add(total, log_alpha(log_alpha.rows() - 1, j));
  }
  return total;
}

[[noreturn]] void throw_impossible(const Eigen::Ref<const Eigen::MatrixXd>& log_B) {
  for (Eigen::Index t = 0; t < log_B.rows(); ++t) {
    if (log_B.row(t).maxCoeff() == kLogZero) {
      throw NumericalError(
          fmt::format("forward-backward: frame {} has probability zero under every state", t));
    }
  }
  throw NumericalError(
      "forward-backward: the sequence has probability zero under the model (no state path "
      "allowed by the transitions explains it)");
}

}  // namespace

namespace {

// Everything after the recursions for one lane: γ into `gamma`, the step log-likelihoods and
// Σξ into `result` (whose gamma stays empty), or the log-space recursion where the scaled one
// did not hold.
void finish(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
            const Eigen::Ref<const Eigen::MatrixXd>& log_A, const Lane& lane,
            const ForwardBackwardWorkspace& shared, bool transition_counts,
            Eigen::Ref<Eigen::MatrixXd> gamma, ForwardBackwardResult& result) {
  const Eigen::Index T = lane.frames();
  const Eigen::Index n = log_pi.size();
  if (!lane.scaled) {
    result = textbook::forward_backward(log_pi, log_A, lane.log_B, transition_counts);
    gamma = result.gamma;
    result.gamma.resize(0, 0);
    return;
  }
  ForwardBackwardWorkspace& ws = *lane.ws;
  const Eigen::Index np = padded(n);
  result.used_log_space = false;
  result.step_log_likelihood = ws.scale.head(T).array().log() + ws.shift.array();
  result.log_likelihood = result.step_log_likelihood.sum();
  // γ_t ∝ α̂_t ∘ β̂_t, formed in place of β̂ (no longer needed) with frames as columns; each
  // column sums to 1 in exact arithmetic and is renormalised to remove the rounding drift.
  double* beta = ws.beta.data();
  const double* alpha = ws.alpha.data();
  for (Eigen::Index t = 0; t < T; ++t) {
    Eigen::Map<Eigen::ArrayXd> g(beta + t * np, n);
    g *= Eigen::Map<const Eigen::ArrayXd>(alpha + t * np, n);
    g *= 1.0 / g.sum();
  }
  simd::transpose(beta, n, T, np, gamma.data(), gamma.outerStride());
  result.gamma.resize(0, 0);
  if (transition_counts) {
    result.transition_counts.resize(n, n);
    if (T > 1) {
      // Σ_t ξ_t(i, j) = A(i, j) Σ_t α̂_t(i) v_{t+1}(j): one matrix product over all frames.
      ws.counts.setZero(np, n);
      simd::outer_accumulate(ws.alpha.data(), np, ws.emission.data() + np, 1, np, np, n, T - 1,
                             ws.counts.data(), np);
      result.transition_counts =
          ws.counts.topRows(n).cwiseProduct(shared.transition.topLeftCorner(n, n));
    } else {
      result.transition_counts.setZero();
    }
  } else {
    result.transition_counts.resize(0, 0);
  }
}

void check_task(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                const Eigen::Ref<const Eigen::MatrixXd>& log_B,
                const Eigen::Ref<const Eigen::MatrixXd>& gamma) {
  check_shapes(log_pi, log_A, log_B);
  if (log_B.rows() == 0) throw NumericalError("forward-backward: the sequence has no frames");
  if (gamma.rows() != log_B.rows()) {
    throw DimensionError("posterior rows (frames)", log_B.rows(), gamma.rows());
  }
  if (gamma.cols() != log_B.cols()) {
    throw DimensionError("posterior columns (states)", log_B.cols(), gamma.cols());
  }
}

}  // namespace

void forward_backward(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                      const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                      const Eigen::Ref<const Eigen::MatrixXd>& log_B, bool transition_counts,
                      Eigen::Ref<Eigen::MatrixXd> gamma, ForwardBackwardResult& result,
                      ForwardBackwardWorkspace& ws) {
  check_task(log_pi, log_A, log_B, gamma);
  prepare_transition(log_A, ws);
  Lane lane = lane_of(log_B, ws);
  const std::span<Lane> lanes(&lane, 1);
  scaled_forward(log_pi, ws.transition_t, lanes);
  scaled_backward(ws.transition, log_pi.size(), lanes);
  finish(log_pi, log_A, lane, ws, transition_counts, gamma, result);
}

void forward_backward(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                      const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                      const Eigen::Ref<const Eigen::MatrixXd>& log_B, bool transition_counts,
                      ForwardBackwardResult& result, ForwardBackwardWorkspace& ws) {
  check_shapes(log_pi, log_A, log_B);
  Eigen::MatrixXd gamma(log_B.rows(), log_B.cols());
  forward_backward(log_pi, log_A, log_B, transition_counts, gamma, result, ws);
  result.gamma = std::move(gamma);
}

ForwardBackwardResult forward_backward(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                                       const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                                       const Eigen::Ref<const Eigen::MatrixXd>& log_B,
                                       bool transition_counts) {
  ForwardBackwardResult result;
  ForwardBackwardWorkspace ws;
  forward_backward(log_pi, log_A, log_B, transition_counts, result, ws);
  return result;
}

namespace detail {

void forward_backward_batch(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                            const Eigen::Ref<const Eigen::MatrixXd>& log_A, bool transition_counts,
                            std::span<const ForwardBackwardTask> tasks,
                            std::vector<ForwardBackwardWorkspace>& workspaces) {
  if (tasks.empty()) return;
  for (const ForwardBackwardTask& task : tasks) check_task(log_pi, log_A, task.log_B, task.gamma);
  if (workspaces.size() < tasks.size()) workspaces.resize(tasks.size());
  ForwardBackwardWorkspace& shared = workspaces.front();
  prepare_transition(log_A, shared);
  std::vector<Lane> lanes;
  lanes.reserve(tasks.size());
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    lanes.push_back(lane_of(tasks[k].log_B, workspaces[k]));
  }
  scaled_forward(log_pi, shared.transition_t, lanes);
  scaled_backward(shared.transition, log_pi.size(), lanes);
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    finish(log_pi, log_A, lanes[k], shared, transition_counts, tasks[k].gamma, *tasks[k].result);
  }
}

}  // namespace detail

double log_likelihood(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                      const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                      const Eigen::Ref<const Eigen::MatrixXd>& log_B) {
  check_shapes(log_pi, log_A, log_B);
  if (log_B.rows() == 0) return 0.0;
  ForwardBackwardWorkspace ws;
  if (scaled_forward_one(log_pi, log_A, log_B, ws)) {
    return (ws.scale.array().log() + ws.shift.array()).sum();
  }
  return last_row_log_sum(textbook_log_alpha(log_pi, log_A, log_B));
}

Eigen::MatrixXd forward_log_alpha(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                                  const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                                  const Eigen::Ref<const Eigen::MatrixXd>& log_B) {
  check_shapes(log_pi, log_A, log_B);
  const Eigen::Index T = log_B.rows();
  ForwardBackwardWorkspace ws;
  if (T == 0 || !scaled_forward_one(log_pi, log_A, log_B, ws)) {
    return textbook_log_alpha(log_pi, log_A, log_B);
  }
  // log α_t = log α̂_t + Σ_{s ≤ t} log P(o_s | o_<s).
  Eigen::MatrixXd log_alpha =
      ws.alpha.topLeftCorner(log_pi.size(), T).array().log().matrix().transpose();
  double cumulative = 0.0;
  for (Eigen::Index t = 0; t < T; ++t) {
    cumulative += std::log(ws.scale(t)) + ws.shift(t);
    log_alpha.row(t).array() += cumulative;
  }
  return log_alpha;
}

Eigen::MatrixXd backward_log_beta(const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                                  const Eigen::Ref<const Eigen::MatrixXd>& log_B) {
  const Eigen::Index n = log_A.rows();
  const Eigen::Index T = log_B.rows();
  // β does not depend on π; a uniform π only serves the scale factors.
  const Eigen::VectorXd log_pi =
      Eigen::VectorXd::Constant(n, -std::log(static_cast<double>(std::max<Eigen::Index>(n, 1))));
  check_shapes(log_pi, log_A, log_B);
  ForwardBackwardWorkspace ws;
  if (T == 0) return textbook_log_beta(log_A, log_B);
  prepare_transition(log_A, ws);
  Lane lane = lane_of(log_B, ws);
  const std::span<Lane> lanes(&lane, 1);
  scaled_forward(log_pi, ws.transition_t, lanes);
  scaled_backward(ws.transition, n, lanes);
  if (!lane.scaled) return textbook_log_beta(log_A, log_B);
  // log β_t = log β̂_t + Σ_{s > t} log P(o_s | o_<s).
  Eigen::MatrixXd log_beta = ws.beta.topLeftCorner(n, T).array().log().matrix().transpose();
  double cumulative = 0.0;
  for (Eigen::Index t = T - 1; t >= 0; --t) {
    log_beta.row(t).array() += cumulative;
    cumulative += std::log(ws.scale(t)) + ws.shift(t);
  }
  return log_beta;
}

void viterbi_step_scores(const Eigen::Ref<const Eigen::VectorXd>& delta_prev,
                         const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                         const Eigen::Ref<const Eigen::VectorXd>& log_b_t,
                         Eigen::Ref<Eigen::VectorXd> delta_out) {
  const Eigen::Index n = delta_prev.size();
  assert(log_A.rows() == n && log_A.cols() == n && log_b_t.size() == n && delta_out.size() == n);
  // Column j of log_A is contiguous, so each max is a vectorised reduction.
  for (Eigen::Index j = 0; j < n; ++j) {
    delta_out(j) = (log_A.col(j) + delta_prev).maxCoeff() + log_b_t(j);
  }
}

Eigen::Index viterbi_backpointer(const Eigen::Ref<const Eigen::VectorXd>& delta_prev,
                                 const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                                 Eigen::Index state) {
  Eigen::Index best = 0;
  double best_score = delta_prev(0) + log_A(0, state);
  for (Eigen::Index i = 1; i < delta_prev.size(); ++i) {
    const double score = delta_prev(i) + log_A(i, state);
    if (score > best_score) {
      best_score = score;
      best = i;
    }
  }
  return best;
}

void viterbi_step(const Eigen::Ref<const Eigen::VectorXd>& delta_prev,
                  const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                  const Eigen::Ref<const Eigen::VectorXd>& log_b_t,
                  Eigen::Ref<Eigen::VectorXd> delta_out,
                  Eigen::Ref<Eigen::VectorXi> backpointer_out) {
  viterbi_step_scores(delta_prev, log_A, log_b_t, delta_out);
  for (Eigen::Index j = 0; j < delta_prev.size(); ++j) {
    backpointer_out(j) = static_cast<int>(viterbi_backpointer(delta_prev, log_A, j));
  }
}

namespace {
Eigen::Index first_max_index(const Eigen::Ref<const Eigen::VectorXd>& v) {
  Eigen::Index best = 0;
  for (Eigen::Index i = 1; i < v.size(); ++i) {
    if (v(i) > v(best)) best = i;
  }
  return best;
}
}  // namespace

ViterbiPath viterbi(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                    const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                    const Eigen::Ref<const Eigen::MatrixXd>& log_B) {
  check_shapes(log_pi, log_A, log_B);
  const Eigen::Index T = log_B.rows();
  const Eigen::Index n = log_pi.size();
  ViterbiPath path;
  path.states = Eigen::VectorXi::Zero(T);
  if (T == 0) return path;
  const Eigen::MatrixXd log_b = log_B.transpose();  // column t = frame t, contiguous
  // Row i of log_A as a contiguous column, so that the step is a sum of columns.
  const Eigen::MatrixXd log_A_t = log_A.transpose();
  const Eigen::VectorXd row_max = log_A.rowwise().maxCoeff();
  Eigen::MatrixXd delta(n, T);
  delta.col(0) = log_pi + log_b.col(0);
  std::vector<Eigen::Index> live;
  live.reserve(static_cast<std::size_t>(n));
  for (Eigen::Index t = 1; t < T; ++t) {
    const auto previous = delta.col(t - 1);
    Eigen::Index leader = 0;
    const double best_previous = previous.maxCoeff(&leader);
    // Exact pruning: every score of frame t is at least δ_{t−1}(leader) + min_j log A(leader, j),
    // so a state i with δ_{t−1}(i) + max_j log A(i, j) strictly below that bound can never be
    // the (first) arg max of any state; leaving it out changes neither scores nor ties.
    const double bound = best_previous + log_A.row(leader).minCoeff();
    live.clear();
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!(previous(i) + row_max(i) < bound)) live.push_back(i);
    }
    auto out = delta.col(t);
    out = log_A_t.col(live.front()).array() + previous(live.front());
    for (std::size_t k = 1; k < live.size(); ++k) {
      const Eigen::Index i = live[k];
      out = out.cwiseMax((log_A_t.col(i).array() + previous(i)).matrix());
    }
    out += log_b.col(t);
  }
  Eigen::Index state = first_max_index(delta.col(T - 1));
  path.log_score = delta(state, T - 1);
  if (path.log_score == kLogZero) return path;
  path.states(T - 1) = static_cast<int>(state);
  for (Eigen::Index t = T - 1; t >= 1; --t) {
    state = viterbi_backpointer(delta.col(t - 1), log_A, state);
    path.states(t - 1) = static_cast<int>(state);
  }
  return path;
}

namespace textbook {

ForwardBackwardResult forward_backward(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                                       const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                                       const Eigen::Ref<const Eigen::MatrixXd>& log_B,
                                       bool transition_counts) {
  check_shapes(log_pi, log_A, log_B);
  const Eigen::Index T = log_B.rows();
  const Eigen::Index n = log_pi.size();
  if (T == 0) throw NumericalError("forward-backward: the sequence has no frames");
  ForwardBackwardResult result;
  result.used_log_space = true;
  const Eigen::MatrixXd log_alpha = textbook_log_alpha(log_pi, log_A, log_B);
  const Eigen::MatrixXd log_beta = textbook_log_beta(log_A, log_B);
  result.log_likelihood = last_row_log_sum(log_alpha);
  if (result.log_likelihood == kLogZero) throw_impossible(log_B);
  result.step_log_likelihood.resize(T);
  double previous = 0.0;
  for (Eigen::Index t = 0; t < T; ++t) {
    double row = kLogZero;
    for (Eigen::Index j = 0; j < n; ++j) row = log_add(row, log_alpha(t, j));
    result.step_log_likelihood(t) = row - previous;
    previous = row;
  }
  result.gamma.resize(T, n);
  for (Eigen::Index t = 0; t < T; ++t) {
    for (Eigen::Index j = 0; j < n; ++j) {
      result.gamma(t, j) = std::exp(log_alpha(t, j) + log_beta(t, j) - result.log_likelihood);
    }
  }
  if (transition_counts) {
    result.transition_counts = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index t = 0; t + 1 < T; ++t) {
      for (Eigen::Index i = 0; i < n; ++i) {
        for (Eigen::Index j = 0; j < n; ++j) {
          result.transition_counts(i, j) +=
              std::exp(log_alpha(t, i) + log_A(i, j) + log_B(t + 1, j) + log_beta(t + 1, j) -
                       result.log_likelihood);
        }
      }
    }
  }
  return result;
}

ViterbiPath viterbi(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                    const Eigen::Ref<const Eigen::MatrixXd>& log_A,
                    const Eigen::Ref<const Eigen::MatrixXd>& log_B) {
  check_shapes(log_pi, log_A, log_B);
  const Eigen::Index T = log_B.rows();
  const Eigen::Index n = log_pi.size();
  ViterbiPath path;
  path.states = Eigen::VectorXi::Zero(T);
  if (T == 0) return path;
  Eigen::MatrixXd delta(T, n);
  Eigen::MatrixXi back(T, n);
  for (Eigen::Index j = 0; j < n; ++j) delta(0, j) = log_pi(j) + log_B(0, j);
  for (Eigen::Index t = 1; t < T; ++t) {
    for (Eigen::Index j = 0; j < n; ++j) {
      Eigen::Index best = 0;
      double best_score = delta(t - 1, 0) + log_A(0, j);
      for (Eigen::Index i = 1; i < n; ++i) {
        const double score = delta(t - 1, i) + log_A(i, j);
        if (score > best_score) {
          best_score = score;
          best = i;
        }
      }
      delta(t, j) = best_score + log_B(t, j);
      back(t, j) = static_cast<int>(best);
    }
  }
  Eigen::Index state = first_max_index(delta.row(T - 1).transpose());
  path.log_score = delta(T - 1, state);
  if (path.log_score == kLogZero) return path;
  path.states(T - 1) = static_cast<int>(state);
  for (Eigen::Index t = T - 1; t >= 1; --t) {
    state = back(t, state);
    path.states(t - 1) = static_cast<int>(state);
  }
  return path;
}

}  // namespace textbook
}  // namespace duet
