// Forward–backward and Viterbi kernels against hand arithmetic, an independent brute-force
// script (tests/reference/hmm_reference.py) and brute-force sums over all paths.
#include "duet/model/hmm_kernels.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "duet/io/error.hpp"
#include "duet/model/log_space.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Textbook 2-state case. π = (0.6, 0.4), A = [[0.7, 0.3], [0.4, 0.6]], b_j(o_t) given:
//   t=0: (0.5, 0.1)   t=1: (0.4, 0.3)   t=2: (0.1, 0.6)
// Forward: α_0 = (0.6·0.5, 0.4·0.1) = (0.30, 0.04)
//   α_1(0) = (0.30·0.7 + 0.04·0.4)·0.4 = 0.226·0.4 = 0.0904
//   α_1(1) = (0.30·0.3 + 0.04·0.6)·0.3 = 0.114·0.3 = 0.0342
//   α_2(0) = (0.0904·0.7 + 0.0342·0.4)·0.1 = 0.07696·0.1 = 0.007696
//   α_2(1) = (0.0904·0.3 + 0.0342·0.6)·0.6 = 0.04764·0.6 = 0.028584
//   P(O) = 0.007696 + 0.028584 = 0.03628
// Viterbi: δ_0 = (0.30, 0.04); δ_1 = (max(0.21, 0.016)·0.4, max(0.09, 0.024)·0.3) = (0.084, 0.027),
//   both from 0; δ_2 = (max(0.0588, 0.0108)·0.1, max(0.0252, 0.0162)·0.6) = (0.00588, 0.01512),
//   both from 0. Best end state 1 (0.01512): path 0, 0, 1.
struct HandCase {
  VectorXd log_pi = VectorXd(2);
  MatrixXd log_A = MatrixXd(2, 2);
  MatrixXd log_B = MatrixXd(3, 2);
  HandCase() {
    log_pi << std::log(0.6), std::log(0.4);
    log_A << std::log(0.7), std::log(0.3), std::log(0.4), std::log(0.6);
    log_B << std::log(0.5), std::log(0.1), std::log(0.4), std::log(0.3), std::log(0.1),
        std::log(0.6);
  }
};

// Relative 1e-12: a handful of products and sums of exact decimals, far above rounding.
constexpr double kHandTolerance = 1e-12;

TEST(HmmKernelsHand, ForwardProbabilities) {
  const HandCase c;
  const MatrixXd log_alpha = forward_log_alpha(c.log_pi, c.log_A, c.log_B);
  const double expected[3][2] = {{0.30, 0.04}, {0.0904, 0.0342}, {0.007696, 0.028584}};
  for (int t = 0; t < 3; ++t) {
    for (int j = 0; j < 2; ++j) {
      EXPECT_NEAR(std::exp(log_alpha(t, j)), expected[t][j], kHandTolerance * expected[t][j]);
    }
  }
  EXPECT_NEAR(log_likelihood(c.log_pi, c.log_A, c.log_B), std::log(0.03628), kHandTolerance);
  EXPECT_NEAR(forward_backward(c.log_pi, c.log_A, c.log_B).log_likelihood, std::log(0.03628),
              kHandTolerance);
}

TEST(HmmKernelsHand, ViterbiPath) {
  const HandCase c;
  for (const ViterbiPath& path :
       {viterbi(c.log_pi, c.log_A, c.log_B), textbook::viterbi(c.log_pi, c.log_A, c.log_B)}) {
    ASSERT_EQ(path.states.size(), 3);
    EXPECT_EQ(path.states(0), 0);
    EXPECT_EQ(path.states(1), 0);
    EXPECT_EQ(path.states(2), 1);
    EXPECT_NEAR(path.log_score, std::log(0.01512), kHandTolerance);
  }
}

TEST(HmmKernelsHand, ViterbiStepBackpointers) {
  const HandCase c;
  VectorXd delta0 = c.log_pi + c.log_B.row(0).transpose();
  VectorXd delta1(2);
  Eigen::VectorXi back(2);
  viterbi_step(delta0, c.log_A, c.log_B.row(1).transpose(), delta1, back);
  EXPECT_NEAR(std::exp(delta1(0)), 0.084, 1e-15);
  EXPECT_NEAR(std::exp(delta1(1)), 0.027, 1e-15);
  EXPECT_EQ(back(0), 0);
  EXPECT_EQ(back(1), 0);
}

// The 3-state, 6-frame model of tests/reference/hmm_reference.py (copied parameters).
struct ScriptCase {
  VectorXd log_pi = VectorXd(3);
  MatrixXd log_A = MatrixXd(3, 3);
  MatrixXd log_B = MatrixXd(6, 3);
  ScriptCase() {
    log_pi << 0.5, 0.3, 0.2;
    log_A << 0.80, 0.15, 0.05, 0.10, 0.70, 0.20, 0.25, 0.25, 0.50;
    log_B << 0.60, 0.10, 0.02, 0.50, 0.20, 0.05, 0.05, 0.60, 0.10, 0.01, 0.30, 0.40, 0.02, 0.05,
        0.70, 0.30, 0.30, 0.30;
    log_pi = log_pi.array().log();
    log_A = log_A.array().log();
    log_B = log_B.array().log();
  }
};

// key → rows of numbers from hmm_reference_output.txt ("gamma 3 …" → key "gamma", row 3).
std::multimap<std::string, std::vector<double>> read_reference() {
  std::ifstream in(test::reference_dir() / "hmm_reference_output.txt");
  EXPECT_TRUE(in) << "missing tests/reference/hmm_reference_output.txt";
  std::multimap<std::string, std::vector<double>> values;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string key;
    fields >> key;
    std::vector<double> numbers;
    for (double v; fields >> v;) numbers.push_back(v);
    values.emplace(key, numbers);
  }
  return values;
}

std::vector<std::vector<double>> rows_of(const std::multimap<std::string, std::vector<double>>& m,
                                         const std::string& key) {
  std::vector<std::vector<double>> rows;
  auto [begin, end] = m.equal_range(key);
  for (auto it = begin; it != end; ++it) rows.push_back(it->second);
  return rows;
}

using ForwardBackwardFn =
    std::function<ForwardBackwardResult(const VectorXd&, const MatrixXd&, const MatrixXd&)>;
struct Implementation {
  const char* name;
  ForwardBackwardFn run;
};

class HmmKernelsReference : public ::testing::TestWithParam<Implementation> {};

// 1e-12: the script prints 17 digits; the kernels differ from it only by rounding (≈1e-15).
TEST_P(HmmKernelsReference, MatchesBruteForceScript) {
  const ScriptCase c;
  const auto ref = read_reference();
  const ForwardBackwardResult r = GetParam().run(c.log_pi, c.log_A, c.log_B);
  EXPECT_NEAR(r.log_likelihood, rows_of(ref, "log_likelihood").at(0).at(0), 1e-12);
  EXPECT_NEAR(r.step_log_likelihood.sum(), r.log_likelihood, 1e-12);
  const auto gamma = rows_of(ref, "gamma");
  ASSERT_EQ(gamma.size(), 6u);
  for (int t = 0; t < 6; ++t) {
    ASSERT_EQ(gamma[t].at(0), t);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(r.gamma(t, j), gamma[t].at(j + 1), 1e-12);
  }
  const auto xi = rows_of(ref, "xi_sum");
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(r.transition_counts(i, j), xi[i].at(j + 1), 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Implementations, HmmKernelsReference,
    ::testing::Values(Implementation{"scaled",
                                     [](const VectorXd& p, const MatrixXd& a, const MatrixXd& b) {
                                       return forward_backward(p, a, b);
                                     }},
                      Implementation{"textbook",
                                     [](const VectorXd& p, const MatrixXd& a, const MatrixXd& b) {
                                       return textbook::forward_backward(p, a, b);
                                     }}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(HmmKernelsScript, ForwardAlphaAndViterbi) {
  const ScriptCase c;
  const auto ref = read_reference();
  const MatrixXd log_alpha = forward_log_alpha(c.log_pi, c.log_A, c.log_B);
  const auto alpha = rows_of(ref, "log_alpha");
  for (int t = 0; t < 6; ++t) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(log_alpha(t, j), alpha[t].at(j + 1), 1e-12);
  }
  const ViterbiPath path = viterbi(c.log_pi, c.log_A, c.log_B);
  const auto expected = rows_of(ref, "viterbi_path").at(0);
  for (int t = 0; t < 6; ++t) EXPECT_EQ(path.states(t), static_cast<int>(expected.at(t)));
  EXPECT_NEAR(path.log_score, rows_of(ref, "viterbi_log_score").at(0).at(0), 1e-12);
}

// A random model with n states and T frames; emissions spread over ~±10 nats.
struct RandomCase {
  VectorXd log_pi;
  MatrixXd log_A;
  MatrixXd log_B;
  RandomCase(int n, int T, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.05, 1.0);
    VectorXd pi(n);
    MatrixXd A(n, n);
    for (int i = 0; i < n; ++i) pi(i) = u(rng);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = u(rng);
    pi /= pi.sum();
    A.array().colwise() /= A.rowwise().sum().array();
    log_pi = pi.array().log();
    log_A = A.array().log();
    log_B.resize(T, n);
    std::uniform_real_distribution<double> e(-10.0, 0.0);
    for (int t = 0; t < T; ++t)
      for (int j = 0; j < n; ++j) log_B(t, j) = e(rng);
  }
};

// Brute force: log Σ over all n^T paths of log π + Σ log A + Σ log b.
double brute_force_log_likelihood(const RandomCase& c) {
  const int n = static_cast<int>(c.log_pi.size());
  const int T = static_cast<int>(c.log_B.rows());
  std::vector<int> q(T, 0);
  double total = kLogZero;
  while (true) {
    double lp = c.log_pi(q[0]) + c.log_B(0, q[0]);
    for (int t = 1; t < T; ++t) lp += c.log_A(q[t - 1], q[t]) + c.log_B(t, q[t]);
    total = log_add(total, lp);
    int k = T - 1;
    while (k >= 0 && ++q[k] == n) q[k--] = 0;
    if (k < 0) break;
  }
  return total;
}

class HmmKernelsProperty : public ::testing::TestWithParam<int> {};

TEST_P(HmmKernelsProperty, BruteForceLikelihoodAndPosteriors) {
  const int seed = GetParam();
  const int n = 2 + seed % 3;
  const int T = 1 + seed % 6;
  const RandomCase c(n, T, static_cast<std::uint64_t>(seed));
  const ForwardBackwardResult r = forward_backward(c.log_pi, c.log_A, c.log_B);
  // 1e-10: sums of at most 4^6 terms, relative rounding ~1e-14.
  EXPECT_NEAR(r.log_likelihood, brute_force_log_likelihood(c), 1e-10);
  EXPECT_NEAR(log_likelihood(c.log_pi, c.log_A, c.log_B), r.log_likelihood, 1e-10);
  for (int t = 0; t < T; ++t) EXPECT_NEAR(r.gamma.row(t).sum(), 1.0, 1e-12);
  EXPECT_GE(r.gamma.minCoeff(), 0.0);
  // Σ_j Σξ(i, j) = Σ_{t < T−1} γ_t(i): expected departures from i.
  const VectorXd departures = r.gamma.topRows(T - 1).colwise().sum().transpose();
  for (int i = 0; i < n; ++i) EXPECT_NEAR(r.transition_counts.row(i).sum(), departures(i), 1e-10);
  // log α_t + log β_t log-sums to log P(O) at every t.
  const MatrixXd la = forward_log_alpha(c.log_pi, c.log_A, c.log_B);
  const MatrixXd lb = backward_log_beta(c.log_A, c.log_B);
  for (int t = 0; t < T; ++t) {
    EXPECT_NEAR(log_sum_exp((la.row(t) + lb.row(t)).transpose()), r.log_likelihood, 1e-10);
  }
  const ViterbiPath fast = viterbi(c.log_pi, c.log_A, c.log_B);
  const ViterbiPath slow = textbook::viterbi(c.log_pi, c.log_A, c.log_B);
  EXPECT_EQ(fast.states, slow.states);
  EXPECT_EQ(fast.log_score, slow.log_score);  // the same additions in the same order
  EXPECT_LE(fast.log_score, r.log_likelihood);
}

INSTANTIATE_TEST_SUITE_P(Seeds, HmmKernelsProperty, ::testing::Range(1, 61));

TEST(HmmKernels, LongSequenceNeverUnderflows) {
  // 10⁴ frames at ~−5 nats a frame: P(O) ≈ e^−50000, far below the smallest double.
  const RandomCase c(6, 10000, 7);
  const ForwardBackwardResult fast = forward_backward(c.log_pi, c.log_A, c.log_B);
  const ForwardBackwardResult slow = textbook::forward_backward(c.log_pi, c.log_A, c.log_B);
  EXPECT_FALSE(fast.used_log_space);
  ASSERT_TRUE(std::isfinite(fast.log_likelihood));
  // Relative 1e-10: 10⁴ accumulated roundings of ~1e-16 each.
  EXPECT_NEAR(fast.log_likelihood, slow.log_likelihood, 1e-10 * std::abs(slow.log_likelihood));
  EXPECT_LT((fast.gamma - slow.gamma).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((fast.transition_counts - slow.transition_counts).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_EQ(viterbi(c.log_pi, c.log_A, c.log_B).states,
            textbook::viterbi(c.log_pi, c.log_A, c.log_B).states);
}

// γ written into the caller's rows of a matrix stacking three sequences (as Baum–Welch does):
// the same bits as the value-returning call, rows sum to 1, log P(O) as the textbook log-space
// forward pass, and the other sequences' rows untouched.
TEST(HmmKernels, PosteriorsIntoCallersRows) {
  const int n = 7;
  const std::vector<int> lengths = {40, 1, 23};
  MatrixXd stacked = MatrixXd::Constant(64, n, -7.0);
  ForwardBackwardWorkspace ws;
  ForwardBackwardResult into;
  int row = 0;
  for (std::size_t k = 0; k < lengths.size(); ++k) {
    const RandomCase c(n, lengths[k], 30 + k);
    forward_backward(c.log_pi, c.log_A, c.log_B, true, stacked.middleRows(row, lengths[k]), into,
                     ws);
    EXPECT_EQ(into.gamma.size(), 0);
    const ForwardBackwardResult alone = forward_backward(c.log_pi, c.log_A, c.log_B);
    EXPECT_EQ(MatrixXd(stacked.middleRows(row, lengths[k])), alone.gamma);
    EXPECT_EQ(into.step_log_likelihood, alone.step_log_likelihood);
    EXPECT_EQ(into.transition_counts, alone.transition_counts);
    EXPECT_EQ(into.log_likelihood, alone.log_likelihood);
    const ForwardBackwardResult slow = textbook::forward_backward(c.log_pi, c.log_A, c.log_B);
    // 1e-9 relative: a few dozen scaled steps against per-element log-sum-exp, ~1e-14 apart.
    EXPECT_NEAR(into.log_likelihood, slow.log_likelihood, 1e-9 * std::abs(slow.log_likelihood));
    for (int t = row; t < row + lengths[k]; ++t) {
      EXPECT_NEAR(stacked.row(t).sum(), 1.0, 1e-12) << "frame " << t;
    }
    row += lengths[k];
  }
  EXPECT_TRUE((stacked.bottomRows(64 - row).array() == -7.0).all());
  EXPECT_GE(stacked.topRows(row).minCoeff(), 0.0);
}

TEST(HmmKernels, PosteriorsIntoAMatrixOfTheWrongSize) {
  const RandomCase c(3, 5, 2);
  ForwardBackwardWorkspace ws;
  ForwardBackwardResult r;
  MatrixXd short_rows(4, 3), wrong_states(5, 2);
  EXPECT_THROW(forward_backward(c.log_pi, c.log_A, c.log_B, true, short_rows, r, ws),
               DimensionError);
  EXPECT_THROW(forward_backward(c.log_pi, c.log_A, c.log_B, true, wrong_states, r, ws),
               DimensionError);
}

TEST(HmmKernels, UnderflowingScaleFallsBackToLogSpace) {
  // State 1 is unreachable (π_1 = 0, A(·, 1) = 0) but explains frame 1 best, by 900 nats: the
  // shifted emission of the reachable state is e^−900 = 0 in double precision.
  VectorXd log_pi(2);
  log_pi << 0.0, kLogZero;
  MatrixXd log_A(2, 2);
  log_A << 0.0, kLogZero, 0.0, kLogZero;
  MatrixXd log_B(3, 2);
  log_B << -1.0, -2.0, -900.0, 0.0, -3.0, -1.0;
  const ForwardBackwardResult r = forward_backward(log_pi, log_A, log_B);
  EXPECT_TRUE(r.used_log_space);
  EXPECT_NEAR(r.log_likelihood, -904.0, 1e-9);  // the only path: state 0 throughout
  EXPECT_NEAR(r.gamma(1, 0), 1.0, 1e-12);
  EXPECT_TRUE(r.gamma.allFinite());
}

TEST(HmmKernels, ImpossibleSequence) {
  VectorXd log_pi(2);
  log_pi << 0.0, kLogZero;
  MatrixXd log_A(2, 2);
  log_A << 0.0, kLogZero, 0.0, kLogZero;
  MatrixXd log_B(2, 2);
  log_B << 0.0, 0.0, kLogZero, 0.0;  // frame 1 only possible in the unreachable state
  EXPECT_EQ(log_likelihood(log_pi, log_A, log_B), kLogZero);
  EXPECT_THROW(forward_backward(log_pi, log_A, log_B), NumericalError);
  EXPECT_EQ(viterbi(log_pi, log_A, log_B).log_score, kLogZero);
}

}  // namespace
}  // namespace duet
