// Forward–backward on several sequences in lock step (src/model/forward_backward_batch.hpp)
// against forward_backward on each alone: the same bits in any grouping, for sequences of
// different lengths, one that needs the log-space fallback, and reused workspaces.
#include "../../src/model/forward_backward_batch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "duet/io/error.hpp"
#include "duet/model/log_space.hpp"

namespace duet {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Model {
  VectorXd log_pi;
  MatrixXd log_A;
};

Model random_model(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.05, 1.0);
  VectorXd pi(n);
  MatrixXd A(n, n);
  for (int i = 0; i < n; ++i) pi(i) = u(rng);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = u(rng);
  A.array().colwise() /= A.rowwise().sum().array();
  return {(pi / pi.sum()).array().log(), A.array().log()};
}

MatrixXd random_log_b(int T, int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> e(-10.0, 0.0);
  MatrixXd log_B(T, n);
  for (int t = 0; t < T; ++t)
    for (int j = 0; j < n; ++j) log_B(t, j) = e(rng);
  return log_B;
}

// Runs the sequences in batches of `batch` through one set of workspaces, γ stacked.
struct BatchRun {
  MatrixXd gamma;
  std::vector<ForwardBackwardResult> results;
};

BatchRun run_batches(const Model& m, const std::vector<MatrixXd>& log_b, std::size_t batch,
                     std::vector<ForwardBackwardWorkspace>& workspaces) {
  const Eigen::Index n = m.log_pi.size();
  Eigen::Index total = 0;
  for (const MatrixXd& b : log_b) total += b.rows();
  BatchRun run{MatrixXd::Constant(total, n, -1.0),
               std::vector<ForwardBackwardResult>(log_b.size())};
  Eigen::Index row = 0;
  for (std::size_t begin = 0; begin < log_b.size(); begin += batch) {
    std::vector<detail::ForwardBackwardTask> tasks;
    for (std::size_t k = begin; k < std::min(log_b.size(), begin + batch); ++k) {
      const Eigen::Index T = log_b[k].rows();
      tasks.push_back({{log_b[k].data(), T, n, Eigen::OuterStride<>(T)},
                       {run.gamma.data() + row, T, n, Eigen::OuterStride<>(total)},
                       &run.results[k]});
      row += T;
    }
    detail::forward_backward_batch(m.log_pi, m.log_A, true, tasks, workspaces);
  }
  return run;
}

void expect_same_as_alone(const Model& m, const std::vector<MatrixXd>& log_b, const BatchRun& run,
                          std::size_t batch) {
  Eigen::Index row = 0;
  for (std::size_t k = 0; k < log_b.size(); ++k) {
    const ForwardBackwardResult alone = forward_backward(m.log_pi, m.log_A, log_b[k]);
    const ForwardBackwardResult& r = run.results[k];
    const Eigen::Index T = log_b[k].rows();
    EXPECT_EQ(MatrixXd(run.gamma.middleRows(row, T)), alone.gamma)
        << "batch " << batch << " sequence " << k;
    EXPECT_EQ(r.gamma.size(), 0);
    EXPECT_EQ(r.log_likelihood, alone.log_likelihood) << "batch " << batch << " sequence " << k;
    EXPECT_EQ(r.step_log_likelihood, alone.step_log_likelihood);
    EXPECT_EQ(r.transition_counts, alone.transition_counts);
    EXPECT_EQ(r.used_log_space, alone.used_log_space);
    row += T;
  }
}

class ForwardBackwardBatch : public ::testing::TestWithParam<int> {};

TEST_P(ForwardBackwardBatch, EveryGroupingGivesEachSequenceItsOwnBits) {
  const int n = GetParam();
  std::mt19937_64 rng(static_cast<std::uint64_t>(n));
  const Model m = random_model(n, rng);
  std::vector<MatrixXd> log_b;
  for (const int T : {40, 1, 2, 17, 40, 3, 25, 60, 9}) log_b.push_back(random_log_b(T, n, rng));
  std::vector<ForwardBackwardWorkspace> workspaces;
  for (const std::size_t batch : {std::size_t{1}, std::size_t{2}, std::size_t{3}, std::size_t{4},
                                  std::size_t{5}, log_b.size()}) {
    const BatchRun run = run_batches(m, log_b, batch, workspaces);
    expect_same_as_alone(m, log_b, run, batch);
    for (Eigen::Index t = 0; t < run.gamma.rows(); ++t) {
      EXPECT_NEAR(run.gamma.row(t).sum(), 1.0, 1e-12) << "frame " << t;
    }
  }
}

// 3 states (one register), 9 (padding), 20 and 70 (several register runs in the kernel).
INSTANTIATE_TEST_SUITE_P(States, ForwardBackwardBatch, ::testing::Values(3, 9, 20, 70));

TEST(ForwardBackwardBatchFallback, OneUnderflowingSequenceLeavesTheOthersScaled) {
  // As HmmKernels.UnderflowingScaleFallsBackToLogSpace: state 1 is unreachable, and frame 1 of
  // sequence 1 is explained by it alone by 900 nats, so only that sequence needs log space.
  VectorXd log_pi(2);
  log_pi << 0.0, kLogZero;
  MatrixXd log_A(2, 2);
  log_A << 0.0, kLogZero, 0.0, kLogZero;
  const Model m{log_pi, log_A};
  std::mt19937_64 rng(3);
  std::vector<MatrixXd> log_b{random_log_b(6, 2, rng), MatrixXd(3, 2), random_log_b(12, 2, rng)};
  log_b[1] << -1.0, -2.0, -900.0, 0.0, -3.0, -1.0;
  std::vector<ForwardBackwardWorkspace> workspaces;
  const BatchRun run = run_batches(m, log_b, log_b.size(), workspaces);
  EXPECT_FALSE(run.results[0].used_log_space);
  EXPECT_TRUE(run.results[1].used_log_space);
  EXPECT_FALSE(run.results[2].used_log_space);
  EXPECT_NEAR(run.results[1].log_likelihood, -904.0, 1e-9);
  expect_same_as_alone(m, log_b, run, log_b.size());
}

TEST(ForwardBackwardBatchFallback, AnImpossibleSequenceThrows) {
  VectorXd log_pi(2);
  log_pi << 0.0, kLogZero;
  MatrixXd log_A(2, 2);
  log_A << 0.0, kLogZero, 0.0, kLogZero;
  std::mt19937_64 rng(5);
  std::vector<MatrixXd> log_b{random_log_b(4, 2, rng), MatrixXd(2, 2)};
  log_b[1] << 0.0, 0.0, kLogZero, 0.0;  // frame 1 only possible in the unreachable state
  std::vector<ForwardBackwardWorkspace> workspaces;
  EXPECT_THROW(run_batches({log_pi, log_A}, log_b, 2, workspaces), NumericalError);
}

}  // namespace
}  // namespace duet
