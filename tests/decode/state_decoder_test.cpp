// The decoders against the textbook Viterbi of the HMM kernels (an independent per-element
// implementation) on many random models, plus hand-worked latency cases and bad inputs.
#include "duet/decode/state_decoder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "duet/io/error.hpp"
#include "duet/model/hmm_kernels.hpp"

namespace duet {
namespace {

struct RandomModel {
  Eigen::VectorXd log_pi;
  Eigen::MatrixXd log_a;
  Eigen::MatrixXd log_b;
};

// Random row-stochastic model; `sparsity` of the transitions are made impossible (−∞), keeping
// the self-transition so every state can always continue.
RandomModel random_model(std::uint64_t seed, double sparsity = 0.0) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> states(2, 8), frames(1, 60);
  std::uniform_real_distribution<double> u(0.05, 1.0);
  std::normal_distribution<double> z(0.0, 3.0);
  const int n = states(rng), t = frames(rng);
  RandomModel m;
  Eigen::VectorXd pi(n);
  for (int i = 0; i < n; ++i) pi(i) = u(rng);
  m.log_pi = (pi / pi.sum()).array().log();
  Eigen::MatrixXd a(n, n);
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) a(i, j) = (i != j && coin(rng) < sparsity) ? 0.0 : u(rng);
  for (int i = 0; i < n; ++i) a.row(i) /= a.row(i).sum();
  m.log_a = a.array().log();
  m.log_b.resize(t, n);
  for (int r = 0; r < t; ++r)
    for (int j = 0; j < n; ++j) m.log_b(r, j) = z(rng);
  return m;
}

Eigen::VectorXi states_of(const std::vector<DecodedState>& decoded) {
  Eigen::VectorXi s(static_cast<Eigen::Index>(decoded.size()));
  for (std::size_t k = 0; k < decoded.size(); ++k) {
    EXPECT_EQ(decoded[k].frame, static_cast<Eigen::Index>(k)) << "frames out of order";
    s(static_cast<Eigen::Index>(k)) = decoded[k].state;
  }
  return s;
}

class RandomModels : public ::testing::TestWithParam<std::uint64_t> {};

// Continuous random emissions make ties impossible in practice, so the paths must be identical.
TEST_P(RandomModels, OnlineUncappedEqualsOfflineViterbi) {
  for (double sparsity : {0.0, 0.5, 0.9}) {
    const RandomModel m = random_model(GetParam(), sparsity);
    const ViterbiPath reference = textbook::viterbi(m.log_pi, m.log_a, m.log_b);
    DecoderOptions options;
    options.kind = DecoderKind::Online;
    const auto decoded = decode_all(options, m.log_pi, m.log_a, m.log_b);
    ASSERT_EQ(static_cast<Eigen::Index>(decoded.size()), m.log_b.rows());
    EXPECT_EQ(states_of(decoded), reference.states);
  }
}

TEST_P(RandomModels, StandardEqualsOfflineViterbi) {
  const RandomModel m = random_model(GetParam());
  DecoderOptions options;
  options.kind = DecoderKind::Standard;
  const auto decoded = decode_all(options, m.log_pi, m.log_a, m.log_b);
  EXPECT_EQ(states_of(decoded), textbook::viterbi(m.log_pi, m.log_a, m.log_b).states);
  for (const auto& d : decoded) EXPECT_EQ(d.latency_frames, m.log_b.rows() - 1 - d.frame);
}

// With T = sequence length and the model's π, each window is the rest of the sequence pinned at
// the previous decision, whose best completion is the offline path's (optimal substructure).
TEST_P(RandomModels, WindowedWithWholeSequenceWindowEqualsStandard) {
  const RandomModel m = random_model(GetParam());
  DecoderOptions options;
  options.kind = DecoderKind::Windowed;
  options.window = std::max<int>(2, static_cast<int>(m.log_b.rows()));
  options.window_start = WindowStart::ModelPrior;
  const auto decoded = decode_all(options, m.log_pi, m.log_a, m.log_b);
  EXPECT_EQ(states_of(decoded), textbook::viterbi(m.log_pi, m.log_a, m.log_b).states);
}

// A capped decoder never exceeds its cap and never emits an impossible transition, because the
// paths that disagree with a forced decision are dropped.
TEST_P(RandomModels, OnlineCapBoundsLatencyAndKeepsPathPossible) {
  const RandomModel m = random_model(GetParam(), 0.6);
  for (int cap : {0, 1, 2, 5}) {
    DecoderOptions options;
    options.kind = DecoderKind::Online;
    options.latency_cap = cap;
    auto decoder = make_decoder(options, m.log_pi, m.log_a);
    std::vector<DecodedState> decoded;
    for (Eigen::Index t = 0; t < m.log_b.rows(); ++t) {
      decoder->push(m.log_b.row(t).transpose(), decoded);
      for (const auto& d : decoded) EXPECT_LE(d.latency_frames, cap);
    }
    decoder->finish(decoded);
    const Eigen::VectorXi s = states_of(decoded);
    ASSERT_EQ(s.size(), m.log_b.rows());
    for (Eigen::Index t = 1; t < s.size(); ++t)
      EXPECT_GT(m.log_a(s(t - 1), s(t)), -std::numeric_limits<double>::infinity())
          << "cap " << cap << " frame " << t;
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, RandomModels, ::testing::Range<std::uint64_t>(1, 201));

// Hand case: 3 states, T = 4. Frame 0 is Middle-started at (3 − 1) / 2 = 1 with latency 0; frame
// k ≥ 1 is decided when frame k + T − 2 = k + 2 arrives (latency 2); the last two at finish.
TEST(WindowedDecoder, LatencyIsWindowMinusTwo) {
  const int n = 3;
  const Eigen::VectorXd log_pi = Eigen::VectorXd::Constant(n, std::log(1.0 / n));
  const Eigen::MatrixXd log_a = Eigen::MatrixXd::Constant(n, n, std::log(1.0 / n));
  DecoderOptions options;
  options.kind = DecoderKind::Windowed;
  options.window = 4;
  options.window_start = WindowStart::Middle;  // the thesis's start
  auto decoder = make_decoder(options, log_pi, log_a);
  std::vector<DecodedState> out;
  const Eigen::VectorXd row = Eigen::Vector3d(0.0, -1.0, -2.0);  // state 0 always best
  for (int t = 0; t < 6; ++t) decoder->push(row, out);
  decoder->finish(out);
  ASSERT_EQ(out.size(), 6u);
  EXPECT_EQ(out[0].state, 1);
  EXPECT_EQ(out[0].latency_frames, 0);
  for (int k = 1; k < 6; ++k) {
    EXPECT_EQ(out[k].state, 0);  // uniform transitions: the emission decides
    EXPECT_EQ(out[k].latency_frames, std::min(2, 5 - k)) << k;
  }
}

// Hand case: a left-to-right chain 0 → 1 (A(1, 0) = 0). Once state 1 is the only survivor path
// ancestor, earlier frames are decided; here with π = (1, 0) frame 0 is state 0 at once (the
// only survivor), latency 0.
TEST(OnlineDecoder, SingleSurvivorDecidesImmediately) {
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd log_pi(2);
  log_pi << 0.0, -inf;
  Eigen::MatrixXd log_a(2, 2);
  log_a << std::log(0.5), std::log(0.5), -inf, 0.0;
  DecoderOptions options;
  auto decoder = make_decoder(options, log_pi, log_a);
  std::vector<DecodedState> out;
  decoder->push(Eigen::Vector2d(0.0, 0.0), out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].state, 0);
  EXPECT_EQ(out[0].latency_frames, 0);
}

TEST(Decoders, BadInputsGiveClearErrors) {
  const Eigen::VectorXd log_pi = Eigen::Vector2d(std::log(0.5), std::log(0.5));
  const Eigen::MatrixXd log_a = Eigen::MatrixXd::Constant(2, 2, std::log(0.5));
  for (DecoderKind kind : {DecoderKind::Standard, DecoderKind::Windowed, DecoderKind::Online}) {
    DecoderOptions options;
    options.kind = kind;
    auto decoder = make_decoder(options, log_pi, log_a);
    std::vector<DecodedState> out;
    EXPECT_THROW(decoder->push(Eigen::Vector3d(0, 0, 0), out), DimensionError);
    EXPECT_THROW(decoder->push(Eigen::Vector2d(0, std::nan("")), out), NumericalError);
    decoder->finish(out);
    EXPECT_TRUE(out.empty()) << "an empty input decodes to nothing";
  }
  DecoderOptions bad;
  bad.window = 1;
  bad.latency_cap = -1;
  try {
    make_decoder(bad, log_pi, log_a);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("window T must be at least 2"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("latency cap"), std::string::npos);
  }
  EXPECT_THROW(make_decoder(DecoderOptions{}, log_pi, Eigen::MatrixXd::Zero(3, 2)), DimensionError);
  EXPECT_THROW(parse_decoder_kind("fast"), InvalidArgument);
}

}  // namespace
}  // namespace duet
