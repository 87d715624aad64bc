// The response pipeline on a tiny hand-set dual model whose right B sequence is worked out by
// hand (both trellis rules), streaming vs batch, the error measure and bad inputs.
#include "duet/decode/response.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "duet/io/error.hpp"

namespace duet {
namespace {

// One point (3 dims), identity eigenspaces (reduced = full), 2 states with Σ = 25 I.
// Training frames: state 0 = {0, 1}, state 1 = {2, 3}; A along x, B along z:
//   A x: 0, 1, 100, 101     B z: 500, 510, 900, 910     (frames 0–1 and 2–3 are two recordings)
DualHmm tiny_model() {
  DualHmmParts p;
  p.point_names_a = {"a"};
  p.point_names_b = {"b"};
  p.fps = 30.0;
  const Eigen::VectorXd zero = Eigen::Vector3d::Zero();
  const Eigen::MatrixXd eye = Eigen::Matrix3d::Identity();
  p.eigenspace_a = Eigenspace(zero, eye, Eigen::Vector3d(3, 2, 1));
  p.eigenspace_b = p.eigenspace_a;
  p.initial = Eigen::Vector2d(0.5, 0.5);
  p.transition.resize(2, 2);
  p.transition << 0.9, 0.1, 0.1, 0.9;
  const Eigen::MatrixXd cov = 25.0 * eye;
  p.emission_a = GaussianEmission(
      {Gaussian(Eigen::Vector3d(0.5, 0, 0), cov), Gaussian(Eigen::Vector3d(100.5, 0, 0), cov)},
      CovarianceType::Full);
  p.emission_b = GaussianEmission(
      {Gaussian(Eigen::Vector3d(0, 0, 505), cov), Gaussian(Eigen::Vector3d(0, 0, 905), cov)},
      CovarianceType::Full);
  p.a_reduced = Eigen::MatrixXd::Zero(4, 3);
  p.a_reduced.col(0) << 0, 1, 100, 101;
  p.b_reduced = Eigen::MatrixXd::Zero(4, 3);
  p.b_reduced.col(2) << 500, 510, 900, 910;
  p.b_frames = p.b_reduced;
  p.next_frame = Eigen::Vector4i(1, 1, 3, 3);
  p.clusters = {{0, 1}, {2, 3}};
  p.mean_b_pose = Eigen::Vector3d(0, 0, 705);
  return DualHmm(std::move(p));
}

MotionClip input_a() {
  MotionClip a;
  a.point_names = {"a"};
  a.positions_mm = Eigen::MatrixXd::Zero(4, 3);
  a.positions_mm.col(0) << 0.9, 0.9, 100.9, 100.9;
  return a;
}

struct HandCase {
  TrellisRule rule;
  DecoderKind decoder;
  double expected_z[4];
};

class TinyModel : public ::testing::TestWithParam<HandCase> {};

// Worked by hand (D = squared distance / 25): states 0, 0, 1, 1 under every decoder.
// dp, follow order: t0 frame 1 (D_A 0.0004 vs 0.0324); t1 prev next(1) = 1 → frame 1 (smoothness
// 0 vs 4); t2 prev 1 (z 510) → frame 2 (390²/25 + 0.0324 < 400²/25 + 0.0004); t3 prev
// next(2) = 3 → frame 3. Thesis: t0 frame 1; t1 Σ_i D_B = 4 for both, × D_A → frame 1; t2
// (400² + 390²)/25 × 0.0324 = 404.5 vs (410² + 400²)/25 × 0.0004 = 5.25 → frame 3; t3 → frame 3.
TEST_P(TinyModel, GivesTheHandWorkedSequence) {
  const HandCase c = GetParam();
  ResponseOptions options = thesis_response_options();
  options.decoder.kind = c.decoder;
  options.decoder.window = 3;
  options.decoder.window_start = WindowStart::ModelPrior;
  options.trellis.rule = c.rule;
  options.smoothing.weights = {1.0};
  const DualHmm model = tiny_model();
  const ResponseResult r = respond(model, input_a(), options);
  ASSERT_EQ(r.b.frames(), 4);
  EXPECT_EQ(r.states, (std::vector<int>{0, 0, 1, 1}));
  for (int t = 0; t < 4; ++t) {
    // Exact: identity eigenspace, weights {1}; 1e-9 covers the reconstruction's rounding.
    EXPECT_NEAR(r.b.positions_mm(t, 2), c.expected_z[t], 1e-9) << t;
    EXPECT_NEAR(r.b.positions_mm(t, 0), 0.0, 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Rules, TinyModel,
    ::testing::Values(
        HandCase{TrellisRule::ShortestPath, DecoderKind::Standard, {510, 510, 900, 910}},
        HandCase{TrellisRule::ShortestPath, DecoderKind::Online, {510, 510, 900, 910}},
        HandCase{TrellisRule::ShortestPath, DecoderKind::Windowed, {510, 510, 900, 910}},
        HandCase{TrellisRule::Thesis, DecoderKind::Standard, {510, 510, 910, 910}},
        HandCase{TrellisRule::Thesis, DecoderKind::Online, {510, 510, 910, 910}}));

// Streaming frame by frame gives the same frames as the batch call, and with the thesis rule
// (causal by nature) the exact online decoder gives what the offline standard decoder gives.
TEST(Response, StreamingEqualsBatchAndOnlineEqualsStandard) {
  const DualHmm model = tiny_model();
  MotionClip a;
  a.point_names = {"a"};
  a.positions_mm = Eigen::MatrixXd::Zero(40, 3);
  for (int t = 0; t < 40; ++t) a.positions_mm(t, 0) = 50.0 + 60.0 * std::sin(0.3 * t);
  ResponseOptions options = thesis_response_options();
  options.trellis.rule = TrellisRule::Thesis;
  options.decoder.kind = DecoderKind::Online;
  const ResponseResult batch = respond(model, a, options);
  ResponseStream stream(model, options);
  Eigen::MatrixXd streamed(40, 3);
  Eigen::Index next = 0;
  auto take = [&](const std::vector<GeneratedFrame>& frames) {
    for (const auto& g : frames) {
      EXPECT_EQ(g.frame, next);
      streamed.row(next++) = g.pose_mm.transpose();
    }
  };
  for (int t = 0; t < 40; ++t) take(stream.push(a.positions_mm.row(t).transpose()));
  take(stream.finish());
  ASSERT_EQ(next, 40);
  EXPECT_EQ(streamed, batch.b.positions_mm);
  options.decoder.kind = DecoderKind::Standard;
  EXPECT_EQ(respond(model, a, options).b.positions_mm, batch.b.positions_mm);
}

TEST(Response, ErrorIsMeanPointDistance) {
  Eigen::MatrixXd g(1, 6), t(1, 6);
  g << 3, 4, 0, 0, 0, 0;  // point 0 off by (3, 4, 0) → 5 mm; point 1 exact
  t.setZero();
  EXPECT_DOUBLE_EQ(per_frame_error_mm(g, t)(0), 2.5);
  EXPECT_THROW(per_frame_error_mm(g, Eigen::MatrixXd::Zero(2, 6)), DimensionError);
}

TEST(Response, BaselinesByHand) {
  const DualHmm model = tiny_model();
  const MotionClip mean = mean_pose_baseline(model, input_a());
  EXPECT_DOUBLE_EQ(mean.positions_mm(2, 2), 705.0);
  const MotionClip nn = nearest_neighbour_baseline(model, input_a());
  // 0.9 is nearest training A 1 (→ B 510), 100.9 nearest 101 (→ B 910).
  EXPECT_DOUBLE_EQ(nn.positions_mm(0, 2), 510.0);
  EXPECT_DOUBLE_EQ(nn.positions_mm(3, 2), 910.0);
}

// The nearest neighbour is found in A's full pose space, not in the model's kept dimensions: a
// training frame that agrees with the input on the kept axis but lies 50 mm off it on another
// loses to one 0.9 mm away.
TEST(Response, NearestNeighbourBaselineUsesTheFullPose) {
  DualHmmParts p = tiny_model().parts();
  p.a_frames = Eigen::MatrixXd::Zero(4, 3);
  p.a_frames.col(0) << 0, 1, 100, 101;
  p.a_frames(1, 2) = 50.0;  // frame 1: (1, 0, 50), equal to (1, 0, 0) in the reduced rows
  const DualHmm model(std::move(p));
  const MotionClip nn = nearest_neighbour_baseline(model, input_a());
  EXPECT_DOUBLE_EQ(nn.positions_mm(0, 2), 500.0);  // frame 0, not frame 1 (510)
  EXPECT_DOUBLE_EQ(nn.positions_mm(3, 2), 910.0);
}

TEST(Response, BadInputsGiveClearErrors) {
  const DualHmm model = tiny_model();
  const ResponseOptions options = thesis_response_options();
  MotionClip other = input_a();
  other.point_names = {"z"};
  try {
    respond(model, other, options);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("point 0 is 'z' where the model has 'a'"),
              std::string::npos);
  }
  MotionClip two;
  two.point_names = {"a", "b"};
  two.positions_mm = Eigen::MatrixXd::Zero(3, 6);
  EXPECT_THROW(respond(model, two, options), DimensionError);
  MotionClip empty;
  empty.point_names = {"a"};
  empty.positions_mm.resize(0, 3);
  EXPECT_THROW(respond(model, empty, options), InvalidArgument);
  MotionClip nan = input_a();
  nan.positions_mm(2, 1) = std::nan("");
  try {
    respond(model, nan, options);
    FAIL();
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 2 point 'a' coordinate y"), std::string::npos);
  }
  ResponseStream stream(model, options);
  EXPECT_THROW(stream.push(Eigen::VectorXd::Zero(6)), DimensionError);
  ResponseOptions bad;
  bad.smoothing.weights = {1.0, 1.0};
  bad.decoder.window = 0;
  EXPECT_THROW(ResponseStream(model, bad), InvalidArgument);
}

// Pairs that all stand one way round: A at x ≈ −500 raising a hand (y of point q), B at x ≈ +500
// answering with the same height. A new person on the other side of the room (x ≈ +500) is
// answered from the other side only with the turned copies: B then stands near x = −500.
TrainingPair raising_pair(double a_x, double b_x, double phase) {
  TrainingPair pair;
  pair.a.point_names = pair.b.point_names = {"p", "q"};
  pair.a.positions_mm.resize(60, 6);
  pair.b.positions_mm.resize(60, 6);
  for (Eigen::Index t = 0; t < 60; ++t) {
    const double h = 1200.0 + 300.0 * std::sin(phase + 0.2 * static_cast<double>(t));
    pair.a.positions_mm.row(t) << a_x, 1000.0, 0.0, a_x, h, 150.0;
    pair.b.positions_mm.row(t) << b_x, 1000.0, 0.0, b_x, h, -150.0;
  }
  return pair;
}

TEST(TurnedCopies, APersonOnTheOtherSideIsAnsweredFromThere) {
  const std::vector<TrainingPair> pairs = {raising_pair(-500.0, 500.0, 0.0),
                                           raising_pair(-520.0, 480.0, 1.0)};
  DualHmmOptions options;
  options.hmm.states = 2;
  options.eigenspace.dims = 3;
  ResponseOptions response;
  response.synthesis = SynthesisKind::Neighbours;
  response.neighbours.k = 3;
  // The test pair is the first pair turned about its midpoint (0, 0): A at +500, B at −500.
  const TrainingPair test = turned_copy(raising_pair(-500.0, 500.0, 0.5));
  options.turned_copies = TurnedCopies::None;
  const DualHmm plain = DualHmm::train(pairs, options);
  options.turned_copies = TurnedCopies::Missing;
  const DualHmm turned = DualHmm::train(pairs, options);
  const double without =
      per_frame_error_mm(respond(plain, test.a, response).b.positions_mm, test.b.positions_mm)
          .mean();
  const double with =
      per_frame_error_mm(respond(turned, test.a, response).b.positions_mm, test.b.positions_mm)
          .mean();
  EXPECT_GT(without, 900.0);  // B answered from where the training B stood, 1 m away
  EXPECT_LT(with, 60.0);
  // The baselines stay a lookup of the recorded pairs: both models give the same answer.
  EXPECT_TRUE(nearest_neighbour_baseline(turned, test.a)
                  .positions_mm.isApprox(nearest_neighbour_baseline(plain, test.a).positions_mm));
}

}  // namespace
}  // namespace duet
