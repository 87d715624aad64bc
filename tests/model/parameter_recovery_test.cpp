// Parameter recovery: sample 20k frames from a known 5-state 3-D HMM, train, and compare the
// trained means and transitions with the true ones after matching states by their means.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "duet/model/gaussian_hmm.hpp"

namespace duet {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

GaussianHmm true_model() {
  MatrixXd A(5, 5);
  A << 0.90, 0.05, 0.03, 0.01, 0.01,  //
      0.02, 0.85, 0.10, 0.02, 0.01,   //
      0.05, 0.05, 0.80, 0.05, 0.05,   //
      0.10, 0.01, 0.01, 0.86, 0.02,   //
      0.03, 0.07, 0.05, 0.05, 0.80;
  MatrixXd means(5, 3);
  means << 0, 0, 0, 4, 0, 0, 0, 4, 0, 0, 0, 4, 4, 4, 4;
  std::vector<Gaussian> states;
  for (int j = 0; j < 5; ++j) {
    MatrixXd cov = MatrixXd::Identity(3, 3) * (0.3 + 0.1 * j);
    cov(0, 1) = cov(1, 0) = 0.1;
    states.emplace_back(means.row(j).transpose(), cov);
  }
  return GaussianHmm(VectorXd::Constant(5, 0.2), A,
                     GaussianEmission(std::move(states), CovarianceType::Full));
}

class ParameterRecovery : public ::testing::TestWithParam<HmmInitialisation> {};

TEST_P(ParameterRecovery, MeansAndTransitions) {
  const GaussianHmm truth = true_model();
  std::mt19937_64 rng(2024);
  std::vector<MatrixXd> sequences;
  for (int k = 0; k < 20; ++k) sequences.push_back(truth.sample(1000, rng).frames);

  GaussianHmmOptions options;
  options.states = 5;
  options.initialisation = GetParam();
  options.baum_welch.max_iterations = 200;
  options.baum_welch.tolerance = 1e-7;
  options.baum_welch.seed = 5;
  BaumWelchReport report;
  const GaussianHmm model = GaussianHmm::train(sequences, options, &report);
  EXPECT_TRUE(report.converged);

  // Match each trained state to the true state of nearest mean; it must be a permutation.
  std::vector<int> match(5);
  std::vector<bool> used(5, false);
  for (int j = 0; j < 5; ++j) {
    int best = 0;
    for (int s = 1; s < 5; ++s) {
      if ((model.emission().state(j).mean() - truth.emission().state(s).mean()).norm() <
          (model.emission().state(j).mean() - truth.emission().state(best).mean()).norm()) {
        best = s;
      }
    }
    ASSERT_FALSE(used[best]) << "two trained states match true state " << best;
    used[best] = true;
    match[j] = best;
  }
  // ~4000 frames a state, σ ≤ 0.84: the standard error of a mean coordinate is ≤ 0.014;
  // 0.06 is above 4 standard errors.
  for (int j = 0; j < 5; ++j) {
    EXPECT_LT((model.emission().state(j).mean() - truth.emission().state(match[j]).mean())
                  .cwiseAbs()
                  .maxCoeff(),
              0.06)
        << "state " << j;
  }
  // ~4000 departures a row: the standard error of p̂ is ≤ √(0.25/4000) ≈ 0.008 (0.005 for
  // p = 0.9); 0.03 is above 3.5 standard errors.
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      EXPECT_NEAR(model.transition()(i, j), truth.transition()(match[i], match[j]), 0.03)
          << "A(" << i << ", " << j << ")";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Initialisations, ParameterRecovery,
                         ::testing::Values(HmmInitialisation::Mixture, HmmInitialisation::KMeans),
                         [](const auto& param_info) {
                           return param_info.param == HmmInitialisation::Mixture ? "Mixture"
                                                                                 : "KMeans";
                         });

}  // namespace
}  // namespace duet
