// GaussianHmm: likelihood against a brute-force path sum with hand-written densities, training
// properties (monotone log-likelihood, thread and seed reproducibility), re-seeding, degenerate
// data, option validation and the JSON round trip.
#include "duet/model/gaussian_hmm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "duet/io/error.hpp"

namespace duet {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

GaussianHmm two_state_1d() {
  VectorXd pi(2);
  pi << 0.7, 0.3;
  MatrixXd A(2, 2);
  A << 0.9, 0.1, 0.2, 0.8;
  return GaussianHmm(
      pi, A,
      GaussianEmission({Gaussian(VectorXd::Constant(1, -1.0), MatrixXd::Constant(1, 1, 0.5)),
                        Gaussian(VectorXd::Constant(1, 2.0), MatrixXd::Constant(1, 1, 2.0))},
                       CovarianceType::Full));
}

double normal_pdf(double x, double mean, double variance) {
  return std::exp(-0.5 * (x - mean) * (x - mean) / variance) / std::sqrt(2.0 * M_PI * variance);
}

TEST(GaussianHmm, LogLikelihoodEqualsBruteForceOverPaths) {
  const GaussianHmm hmm = two_state_1d();
  MatrixXd o(4, 1);
  o << -0.5, 1.5, 2.5, -1.0;
  const double pi[2] = {0.7, 0.3}, A[2][2] = {{0.9, 0.1}, {0.2, 0.8}};
  const double mean[2] = {-1.0, 2.0}, var[2] = {0.5, 2.0};
  double total = 0.0;
  for (int path = 0; path < 16; ++path) {
    int q[4];
    for (int t = 0; t < 4; ++t) q[t] = (path >> t) & 1;
    double p = pi[q[0]] * normal_pdf(o(0, 0), mean[q[0]], var[q[0]]);
    for (int t = 1; t < 4; ++t) p *= A[q[t - 1]][q[t]] * normal_pdf(o(t, 0), mean[q[t]], var[q[t]]);
    total += p;
  }
  // 1e-12: 16 products of four factors, rounding ~1e-15.
  EXPECT_NEAR(hmm.log_likelihood(o), std::log(total), 1e-12);
  const ForwardBackwardResult r = hmm.posteriors(o);
  EXPECT_NEAR(r.log_likelihood, std::log(total), 1e-12);
  for (int t = 0; t < 4; ++t) EXPECT_NEAR(r.gamma.row(t).sum(), 1.0, 1e-12);
}

TEST(GaussianHmm, SampleFollowsModelAndIsSeeded) {
  const GaussianHmm hmm = two_state_1d();
  std::mt19937_64 a(9), b(9);
  const HmmSample s = hmm.sample(20000, a);
  EXPECT_EQ(s.frames, hmm.sample(20000, b).frames);
  // Stationary distribution of A: π∞ = (2/3, 1/3); 20k correlated draws (mixing time ~3.3
  // frames): standard error ≈ √(2/9 · 6.6 / 20000) ≈ 0.009; 0.04 > 4σ.
  EXPECT_NEAR((s.states.array() == 0).cast<double>().mean(), 2.0 / 3.0, 0.04);
}

// Data from a 3-state 2-D model: 6 sequences of 300 frames.
std::vector<MatrixXd> training_data(std::uint64_t seed) {
  VectorXd pi = VectorXd::Constant(3, 1.0 / 3.0);
  MatrixXd A(3, 3);
  A << 0.8, 0.1, 0.1, 0.1, 0.8, 0.1, 0.2, 0.2, 0.6;
  std::vector<Gaussian> g;
  for (int j = 0; j < 3; ++j) {
    g.emplace_back(VectorXd::Constant(2, 2.0 * j), MatrixXd::Identity(2, 2) * 0.6);
  }
  const GaussianHmm truth(pi, A, GaussianEmission(g, CovarianceType::Full));
  std::mt19937_64 rng(seed);
  std::vector<MatrixXd> data;
  for (int k = 0; k < 6; ++k) data.push_back(truth.sample(300, rng).frames);
  return data;
}

GaussianHmmOptions options_for(int states, int threads, CovarianceType type) {
  GaussianHmmOptions o;
  o.states = states;
  o.covariance = type;
  o.baum_welch.threads = threads;
  o.baum_welch.max_iterations = 40;
  o.baum_welch.tolerance = 0.0;  // run every iteration: the history is what is tested
  o.baum_welch.seed = 11;
  return o;
}

class GaussianHmmTraining : public ::testing::TestWithParam<CovarianceType> {};

TEST_P(GaussianHmmTraining, LogLikelihoodNeverDecreases) {
  BaumWelchReport report;
  GaussianHmm::train(training_data(1), options_for(5, 1, GetParam()), &report);
  ASSERT_EQ(report.log_likelihood.size(), 41u);
  EXPECT_TRUE(report.reseeds.empty());
  for (std::size_t k = 1; k < report.log_likelihood.size(); ++k) {
    // EM is monotone; 1e-9 relative allows only summation rounding.
    EXPECT_GE(report.log_likelihood[k],
              report.log_likelihood[k - 1] - 1e-9 * std::abs(report.log_likelihood[k - 1]))
        << "iteration " << k;
  }
}

TEST_P(GaussianHmmTraining, OneAndTwoThreadsAreBitIdentical) {
  const auto data = training_data(2);
  const GaussianHmm one = GaussianHmm::train(data, options_for(4, 1, GetParam()));
  const GaussianHmm two = GaussianHmm::train(data, options_for(4, 2, GetParam()));
  EXPECT_EQ(one.to_json().dump(), two.to_json().dump());
  const GaussianHmm again = GaussianHmm::train(data, options_for(4, 1, GetParam()));
  EXPECT_EQ(one.to_json().dump(), again.to_json().dump());
}

// Eleven sequences of different lengths: Baum–Welch runs them in groups whose make-up follows the
// thread count (4+4+3 at one or three threads, 3+3+3+2 at two), and the model must not notice.
TEST_P(GaussianHmmTraining, SequenceGroupingIsBitIdentical) {
  std::vector<MatrixXd> data;
  for (const MatrixXd& s : training_data(4)) data.push_back(s);
  const std::vector<MatrixXd> more = training_data(5);  // 300 frames each
  for (std::size_t k = 0; k < 5; ++k)                   // 190, 215, 240, 265 and 290 frames
    data.push_back(more[k].topRows(25 * static_cast<Eigen::Index>(data.size()) + 40));
  ASSERT_EQ(data.size(), 11u);
  const std::string one = GaussianHmm::train(data, options_for(4, 1, GetParam())).to_json().dump();
  EXPECT_EQ(GaussianHmm::train(data, options_for(4, 2, GetParam())).to_json().dump(), one);
  EXPECT_EQ(GaussianHmm::train(data, options_for(4, 3, GetParam())).to_json().dump(), one);
}

INSTANTIATE_TEST_SUITE_P(Covariances, GaussianHmmTraining,
                         ::testing::Values(CovarianceType::Full, CovarianceType::Diagonal),
                         [](const auto& param_info) {
                           return param_info.param == CovarianceType::Full ? "Full" : "Diagonal";
                         });

TEST(GaussianHmm, JsonRoundTripIsExact) {
  const GaussianHmm model =
      GaussianHmm::train(training_data(3), options_for(3, 1, CovarianceType::Full));
  const GaussianHmm back = GaussianHmm::from_json(model.to_json());
  EXPECT_EQ(back.transition(), model.transition());
  EXPECT_EQ(back.initial(), model.initial());
  for (Eigen::Index s = 0; s < 3; ++s) {
    EXPECT_EQ(back.emission().state(s).mean(), model.emission().state(s).mean());
    EXPECT_EQ(back.emission().state(s).covariance(), model.emission().state(s).covariance());
  }
  EXPECT_EQ(back.to_json().dump(), model.to_json().dump());
}

TEST(GaussianHmm, FromJsonRejectsInconsistentBody) {
  nlohmann::json j = two_state_1d().to_json();
  j["transition"] = nlohmann::json{{"rows", 1}, {"cols", 1}, {"data", {1.0}}};
  EXPECT_THROW(GaussianHmm::from_json(j, "bad.model"), ParseError);
  EXPECT_THROW(GaussianHmm::from_json(nlohmann::json::object(), "bad.model"), ParseError);
}

// A "type" that is not a string (a fuzzed model file repeated the key with a number, and JSON
// keeps the last) is a ParseError, not the JSON library's type error.
TEST(GaussianHmm, FromJsonRejectsATypeThatIsNotAString) {
  for (const nlohmann::json& type :
       {nlohmann::json(1), nlohmann::json::array(), nlohmann::json()}) {
    nlohmann::json j = two_state_1d().to_json();
    j["type"] = type;
    EXPECT_THROW(GaussianHmm::from_json(j, "bad.model"), ParseError) << type.dump();
  }
  nlohmann::json j = two_state_1d().to_json();
  j["type"] = "gaussian_hmm";
  EXPECT_NO_THROW(GaussianHmm::from_json(j, "good.model"));
}

TEST(GaussianHmm, FixedEmissionsOnlyMoveTransitions) {
  GaussianHmm model = two_state_1d();
  std::mt19937_64 rng(4);
  std::vector<MatrixXd> data{model.sample(500, rng).frames};
  const MatrixXd mean0 = model.emission().state(0).mean();
  BaumWelchOptions o;
  o.update_emissions = false;
  o.max_iterations = 5;
  o.tolerance = 0.0;
  const BaumWelchReport report = model.refine(data, o);
  EXPECT_EQ(model.emission().state(0).mean(), mean0);
  EXPECT_EQ(report.iterations, 5);
}

TEST(GaussianHmm, LostStateIsReseededAndReported) {
  // State 2 sits far from every frame, so it gets no occupancy in the first E-step.
  VectorXd pi = VectorXd::Constant(3, 1.0 / 3.0);
  MatrixXd A = MatrixXd::Constant(3, 3, 1.0 / 3.0);
  std::vector<Gaussian> g{Gaussian(VectorXd::Constant(1, 0.0), MatrixXd::Identity(1, 1)),
                          Gaussian(VectorXd::Constant(1, 3.0), MatrixXd::Identity(1, 1)),
                          Gaussian(VectorXd::Constant(1, 500.0), MatrixXd::Identity(1, 1))};
  GaussianHmm model(pi, A, GaussianEmission(g, CovarianceType::Full));
  std::mt19937_64 rng(8);
  std::normal_distribution<double> noise(0.0, 1.0);
  MatrixXd frames(400, 1);
  for (int t = 0; t < 400; ++t) frames(t, 0) = (t % 3 == 0 ? 10.0 : (t % 2) * 3.0) + noise(rng);
  BaumWelchOptions o;
  o.max_iterations = 10;
  const BaumWelchReport report = model.refine({frames}, o);
  ASSERT_FALSE(report.reseeds.empty());
  EXPECT_EQ(report.reseeds.front().state, 2);
  EXPECT_EQ(report.reseeds.front().iteration, 1);
  EXPECT_FALSE(report.events.empty());
  // Re-seeded among the frames (which lie in about [−4, 14]), not left at 500.
  EXPECT_LT(std::abs(model.emission().state(2).mean()(0)), 20.0);
  for (double ll : report.log_likelihood) EXPECT_TRUE(std::isfinite(ll));
  EXPECT_TRUE(model.transition().allFinite());
}

TEST(GaussianHmm, ValidationListsEveryProblem) {
  GaussianHmmOptions o;
  o.states = 0;
  o.baum_welch.tolerance = -1.0;
  o.baum_welch.threads = -2;
  o.baum_welch.transition_floor = 1.5;
  EXPECT_EQ(o.problems().size(), 4u);
  try {
    o.validate();
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("invalid HMM training options: ", 0), 0u) << m;
    EXPECT_NE(m.find("states must be ≥ 1, got 0"), std::string::npos) << m;
    EXPECT_NE(m.find("tolerance"), std::string::npos) << m;
    EXPECT_NE(m.find("threads"), std::string::npos) << m;
    EXPECT_NE(m.find("transition_floor"), std::string::npos) << m;
  }
  EXPECT_THROW(GaussianHmm::train(training_data(1), o), InvalidArgument);
}

// The refit's own problems, each named; Baum–Welch reports them as its own (without the
// thread count, which it sets itself).
TEST(GaussianHmm, RefitOptionsListEveryProblem) {
  EXPECT_TRUE(EmissionRefitOptions{}.problems().empty());
  EmissionRefitOptions refit;
  refit.floor.eigenvalue_floor = 0.0;
  refit.floor.relative_floor = 0.0;
  refit.min_state_occupancy = -1.0;
  refit.threads = -1;
  const std::vector<std::string> p = refit.problems();
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].rfind("covariance floor must not be zero", 0), 0u) << p[0];
  EXPECT_EQ(p[1], "min_state_occupancy must be ≥ 0, got -1");
  EXPECT_EQ(p[2], "threads must be ≥ 0, got -1");
  EXPECT_THROW(refit.validate(), InvalidArgument);
  BaumWelchOptions bw;
  bw.refit = refit;
  EXPECT_EQ(bw.problems().size(), 2u);
}

// Degenerate data: training must finish without NaN (or refuse with a clear message).
struct DegenerateCase {
  const char* name;
  std::vector<MatrixXd> data;
  int states;
};

class GaussianHmmDegenerate : public ::testing::TestWithParam<DegenerateCase> {};

TEST_P(GaussianHmmDegenerate, NoNaN) {
  for (HmmInitialisation init : {HmmInitialisation::Mixture, HmmInitialisation::KMeans}) {
    GaussianHmmOptions o = options_for(GetParam().states, 1, CovarianceType::Full);
    o.initialisation = init;
    o.baum_welch.max_iterations = 5;
    BaumWelchReport report;
    const GaussianHmm model = GaussianHmm::train(GetParam().data, o, &report);
    EXPECT_TRUE(model.transition().allFinite());
    EXPECT_TRUE(model.initial().allFinite());
    for (Eigen::Index s = 0; s < model.states(); ++s) {
      EXPECT_TRUE(model.emission().state(s).mean().allFinite());
      EXPECT_TRUE(model.emission().state(s).covariance().allFinite());
    }
    for (double ll : report.log_likelihood) EXPECT_FALSE(std::isnan(ll));
    EXPECT_FALSE(std::isnan(model.log_likelihood(GetParam().data.front())));
    EXPECT_EQ(model.viterbi(GetParam().data.front()).states.size(), GetParam().data.front().rows());
  }
}

MatrixXd constant_column() {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 1.0);
  MatrixXd m(200, 3);
  for (int t = 0; t < 200; ++t) m.row(t) << noise(rng), 7.0, noise(rng);
  return m;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, GaussianHmmDegenerate,
    ::testing::Values(DegenerateCase{"RepeatedFrames", {MatrixXd::Constant(100, 2, 1.5)}, 3},
                      DegenerateCase{"ConstantDimension", {constant_column()}, 3},
                      DegenerateCase{"SingleFrame", {MatrixXd::Constant(1, 2, 0.25)}, 1},
                      DegenerateCase{"SingleFrameSequences",
                                     {MatrixXd::Constant(1, 2, 0.0), MatrixXd::Constant(1, 2, 1.0),
                                      MatrixXd::Constant(1, 2, 2.0)},
                                     2}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(GaussianHmm, FewerFramesThanStatesIsNumericalError) {
  try {
    GaussianHmm::train({MatrixXd::Zero(3, 2)}, options_for(5, 1, CovarianceType::Full));
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("5 states on 3 frames"), std::string::npos) << e.what();
  }
}

TEST(GaussianHmm, BadInputsAreClearErrors) {
  EXPECT_THROW(GaussianHmm::train({}, options_for(2, 1, CovarianceType::Full)), InvalidArgument);
  EXPECT_THROW(GaussianHmm::train({MatrixXd::Zero(10, 2), MatrixXd::Zero(10, 3)},
                                  options_for(2, 1, CovarianceType::Full)),
               DimensionError);
  MatrixXd nan = MatrixXd::Zero(10, 2);
  nan(4, 1) = std::nan("");
  EXPECT_THROW(GaussianHmm::train({nan}, options_for(2, 1, CovarianceType::Full)), NumericalError);
  EXPECT_THROW(two_state_1d().log_likelihood(MatrixXd::Zero(3, 2)), DimensionError);
}

}  // namespace
}  // namespace duet
