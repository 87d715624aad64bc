// The combined HMM (thesis §7.3–7.4): the block-diagonal join against values worked by hand,
// learning the transition between two well-separated toy HMMs from a sequence that goes from one to
// the other, Gaussians untouched bit for bit by the re-estimation, BIC's choice, and bad
// parameters.
#include "duet/model/combined_hmm.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>

#include "duet/io/error.hpp"

namespace duet {
namespace {

// Two states a part in 2-D; part 1 near (0, 0) / (4, 0), part 2 near (40, 40) / (44, 40): the
// parts are ~50 standard deviations apart, so posteriors are crisp.
GaussianHmm toy_part(double offset, double stay) {
  Eigen::VectorXd initial(2);
  initial << 1.0, 0.0;
  Eigen::MatrixXd transition(2, 2);
  transition << stay, 1.0 - stay, 1.0 - stay, stay;
  std::vector<Gaussian> states;
  states.emplace_back(Eigen::Vector2d(offset, offset), 0.25 * Eigen::Matrix2d::Identity());
  states.emplace_back(Eigen::Vector2d(offset + 4.0, offset), 0.25 * Eigen::Matrix2d::Identity());
  return GaussianHmm(initial, transition,
                     GaussianEmission(std::move(states), CovarianceType::Full));
}

// By hand, ε = 0.1, part 1 = [[0.9, 0.1], [0.1, 0.9]], part 2 = [[1]]: row 0 of A^u is
// (0.9, 0.1, 0.1) / 1.1; row 2 (0.1, 0.1, 1) / 1.2. π^u = (1, 0, 1) / 2 → ((0.5 + 0.1), 0.1,
// 0.6) / 1.3.
TEST(CombinedHmm, JoinMatchesHandComputation) {
  Eigen::VectorXd pi2(1);
  pi2 << 1.0;
  Eigen::MatrixXd a2(1, 1);
  a2 << 1.0;
  std::vector<Gaussian> g2{Gaussian(Eigen::Vector2d(9, 9), Eigen::Matrix2d::Identity())};
  const GaussianHmm part2(pi2, a2, GaussianEmission(g2, CovarianceType::Full));
  const CombinedHmm c = CombinedHmm::join({toy_part(0.0, 0.9), part2}, 0.1);
  const Eigen::MatrixXd& a = c.hmm().transition();
  // 1e-15: one division of numbers near 1.
  EXPECT_NEAR(a(0, 0), 0.9 / 1.1, 1e-15);
  EXPECT_NEAR(a(0, 2), 0.1 / 1.1, 1e-15);
  EXPECT_NEAR(a(2, 0), 0.1 / 1.2, 1e-15);
  EXPECT_NEAR(a(2, 2), 1.0 / 1.2, 1e-15);
  EXPECT_NEAR(c.hmm().initial()(0), 0.6 / 1.3, 1e-15);
  EXPECT_NEAR(c.hmm().initial()(1), 0.1 / 1.3, 1e-15);
  EXPECT_NEAR(c.hmm().initial()(2), 0.6 / 1.3, 1e-15);
  ASSERT_EQ(c.blocks().size(), 2u);
  EXPECT_EQ(c.blocks()[1].first, 2);
  EXPECT_EQ(c.blocks()[1].second, 1);
}

struct ToySequence {
  Eigen::MatrixXd frames;
  Eigen::VectorXi states;  // combined-model state indices (part 2's offset by 2)
};

// 200 frames from part 1, then 200 from part 2: exactly one transition between the parts.
ToySequence toy_sequence(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const HmmSample s1 = toy_part(0.0, 0.9).sample(200, rng);
  const HmmSample s2 = toy_part(40.0, 0.9).sample(200, rng);
  ToySequence out;
  out.frames.resize(400, 2);
  out.frames << s1.frames, s2.frames;
  out.states.resize(400);
  out.states << s1.states, (s2.states.array() + 2).matrix();
  return out;
}

CombinedHmmOptions toy_options() {
  CombinedHmmOptions options;
  options.states_per_part = {2, 2};
  options.epsilon = 1e-4;
  options.part.baum_welch.seed = 5;
  options.joint.max_iterations = 50;
  return options;
}

TEST(CombinedHmm, LearnsTheTransitionBetweenPartsFromData) {
  const ToySequence data = toy_sequence(11);
  CombinedHmmReport report;
  const CombinedHmm c = CombinedHmm::train({data.frames}, {200}, toy_options(), &report);
  ASSERT_EQ(report.parts.size(), 2u);
  EXPECT_EQ(report.parts[0].frames, 200);
  const Eigen::MatrixXd& a = c.hmm().transition();

  // Exactly one part-1 → part-2 transition happens. With crisp posteriors Baum–Welch's fixed
  // point gives A(i, j) = (#i→j) / (#frames in i, excluding the last frame), so the expected
  // count Σ_{i∈1, j∈2} occ(i) A(i, j) is 1, where occ(i) is the number of frames the sample
  // spent in state i. Which learnt state is which true state: each learnt state's mean is
  // nearest one true mean (parts are 4σ-separated inside, 50σ between).
  const Eigen::Index n = 4;
  Eigen::VectorXd occupancy = Eigen::VectorXd::Zero(n);
  for (Eigen::Index t = 0; t + 1 < data.states.size(); ++t) {
    // Map true state → learnt state by the nearest learnt mean.
    const Eigen::Vector2d truth_mean =
        data.states(t) < 2 ? Eigen::Vector2d(4.0 * data.states(t), 0.0)
                           : Eigen::Vector2d(40.0 + 4.0 * (data.states(t) - 2), 40.0);
    Eigen::Index best = 0;
    for (Eigen::Index j = 1; j < n; ++j) {
      if ((c.hmm().emission().state(j).mean() - truth_mean).norm() <
          (c.hmm().emission().state(best).mean() - truth_mean).norm()) {
        best = j;
      }
    }
    occupancy(best) += 1.0;
  }
  double expected_crossings = 0.0;
  for (Eigen::Index i = 0; i < 2; ++i) expected_crossings += occupancy(i) * a.row(i).tail(2).sum();
  // 0.05: posteriors of 4σ-separated states are crisp but not exactly 0/1.
  EXPECT_NEAR(expected_crossings, 1.0, 0.05);
  // Clearly above the ε it started from (about 1/100 against ε = 1e-4).
  EXPECT_GT(c.block_transition(0, 1), 20.0 * toy_options().epsilon);
  // The way back never happens: its mass shrinks below ε.
  EXPECT_LT(c.block_transition(1, 0), toy_options().epsilon);
  // The joint Baum–Welch is monotone (1e-9 relative: rounding of sums over 400 frames).
  const auto& history = report.joint.log_likelihood;
  for (std::size_t k = 1; k < history.size(); ++k) {
    EXPECT_GE(history[k], history[k - 1] - 1e-9 * std::abs(history[k - 1])) << k;
  }
}

TEST(CombinedHmm, GaussiansAreBitIdenticalBeforeAndAfterReestimation) {
  const ToySequence data = toy_sequence(12);
  CombinedHmmOptions options = toy_options();
  options.joint.max_iterations = 1;  // the join's Gaussians, before any joint M-step
  const CombinedHmm before = CombinedHmm::train({data.frames}, {200}, options);
  CombinedHmm after = before;
  BaumWelchOptions joint;
  joint.update_emissions = true;  // reestimate must override this: the Gaussians stay fixed
  joint.max_iterations = 20;
  after.reestimate({data.frames}, joint);
  EXPECT_NE(before.hmm().transition(), after.hmm().transition());
  for (Eigen::Index j = 0; j < before.hmm().states(); ++j) {
    EXPECT_EQ(before.hmm().emission().state(j).mean(), after.hmm().emission().state(j).mean());
    EXPECT_EQ(before.hmm().emission().state(j).covariance(),
              after.hmm().emission().state(j).covariance());
  }
}

// Part 1 of the toy data has two clusters 8σ apart with 200 frames: BIC over 1–3 states picks 2
// (one state costs a far worse fit; a third adds 6 parameters × log 200 ≈ 32 for nothing).
TEST(CombinedHmm, BicChoosesTheNumberOfStatesOfEachPart) {
  const ToySequence data = toy_sequence(13);
  CombinedHmmOptions options = toy_options();
  options.states_per_part.clear();
  options.bic_min_states = 1;
  options.bic_max_states = 3;
  CombinedHmmReport report;
  const CombinedHmm c = CombinedHmm::train({data.frames}, {200}, options, &report);
  EXPECT_EQ(c.hmm().states(), 4);
  ASSERT_EQ(report.parts.size(), 2u);
  EXPECT_EQ(report.parts[0].bic.size(), 3u);
  EXPECT_EQ(report.parts[0].states, 2);
  EXPECT_EQ(report.parts[1].states, 2);
}

TEST(CombinedHmm, BadParametersGiveClearMessages) {
  const ToySequence data = toy_sequence(14);
  auto message = [&](const CombinedHmmOptions& options, const std::vector<Eigen::Index>& splits) {
    try {
      CombinedHmm::train({data.frames}, splits, options);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no InvalidArgument");
  };
  CombinedHmmOptions options = toy_options();
  EXPECT_NE(message(options, {100, 200}).find("3 parts, but 2 state counts"), std::string::npos);
  EXPECT_NE(message(options, {400}).find("less than the 400 frames"), std::string::npos);
  options.epsilon = 0.0;
  EXPECT_NE(message(options, {200}).find("epsilon"), std::string::npos);
  options = toy_options();
  options.states_per_part = {2, 0};
  EXPECT_NE(message(options, {200}).find("part 2 must have ≥ 1 state"), std::string::npos);
  EXPECT_THROW(parts_between({50, 50}, 100), InvalidArgument);
}

// The part's and the joint Baum–Welch's problems are told apart by their prefix; the part's
// state count is replaced per part, so it is not one.
TEST(CombinedHmm, OptionsNameThePartAndTheJointTraining) {
  CombinedHmmOptions options = toy_options();
  EXPECT_TRUE(options.problems().empty());
  options.part.states = 0;
  options.part.baum_welch.max_iterations = -1;
  options.joint.tolerance = -1.0;
  options.epsilon = 1.0;
  const std::vector<std::string> p = options.problems();
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].rfind("epsilon", 0), 0u) << p[0];
  EXPECT_EQ(p[1], "part: max_iterations must be ≥ 0, got -1");
  EXPECT_EQ(p[2], "joint: tolerance must be ≥ 0, got -1");
  try {
    options.validate();
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "combined HMM: " + p[0] + "; " + p[1] + "; " + p[2]);
  }
}

}  // namespace
}  // namespace duet
