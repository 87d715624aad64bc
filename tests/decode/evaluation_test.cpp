// The evaluation helpers of `duet eval respond`: error curves against hand-computed
// distances, frame-weighted pooling, the train/test split of one recording and the four
// decoder settings.
#include "duet/decode/evaluation.hpp"

#include <gtest/gtest.h>

#include "duet/io/error.hpp"

namespace duet {
namespace {

MotionClip clip_of(const Eigen::MatrixXd& positions) {
  MotionClip clip;
  clip.point_names = {"p", "q"};
  clip.positions_mm = positions;
  return clip;
}

TEST(Evaluation, ErrorCurveIsTheMeanPointDistance) {
  // Frame 0: p off by (3, 4, 0) → 5 mm, q exact → mean 2.5. Frame 1: both off by (0, 0, 2).
  Eigen::MatrixXd truth = Eigen::MatrixXd::Zero(2, 6);
  Eigen::MatrixXd generated = truth;
  generated.row(0).head(3) << 3, 4, 0;
  generated(1, 2) = 2;
  generated(1, 5) = 2;
  const ErrorCurve curve = error_curve(clip_of(generated), clip_of(truth));
  ASSERT_EQ(curve.per_frame_error_mm.size(), 2);
  // Exact in double: 3-4-5 and small integers.
  EXPECT_DOUBLE_EQ(curve.per_frame_error_mm[0], 2.5);
  EXPECT_DOUBLE_EQ(curve.per_frame_error_mm[1], 2.0);
  EXPECT_DOUBLE_EQ(curve.mean_error_mm, 2.25);

  MotionClip renamed = clip_of(truth);
  renamed.point_names = {"p", "r"};
  EXPECT_THROW(error_curve(clip_of(generated), renamed), InvalidArgument);
}

TEST(Evaluation, PoolingWeighsByFrames) {
  PairEvaluation one, two;
  one.decoders.push_back({"standard", {1.0, Eigen::VectorXd::Constant(1, 1.0), {}, {}}, {}, {}});
  two.decoders.push_back({"standard", {4.0, Eigen::VectorXd::Constant(3, 4.0), {}, {}}, {}, {}});
  one.mean_pose_baseline = {0.0, Eigen::VectorXd::Zero(1), {}, {}};
  two.mean_pose_baseline = {8.0, Eigen::VectorXd::Constant(3, 8.0), {}, {}};
  // (1 + 3 · 4) / 4 frames, not (1 + 4) / 2 pairs.
  EXPECT_DOUBLE_EQ(pooled_mean_error_mm({one, two}, "standard"), 13.0 / 4.0);
  EXPECT_DOUBLE_EQ(pooled_mean_error_mm({one, two}, "mean_pose"), 6.0);
  EXPECT_THROW(pooled_mean_error_mm({one}, "windowed"), InvalidArgument);
}

TEST(Evaluation, SplitPairKeepsEveryFrameOnce) {
  Eigen::MatrixXd frames(5, 6);
  for (int t = 0; t < 5; ++t) frames.row(t).setConstant(t);
  const TrainingPair pair{clip_of(frames), clip_of(frames)};
  const auto [train, test] = split_pair(pair, 3);
  EXPECT_EQ(train.a.frames(), 3);
  EXPECT_EQ(test.b.frames(), 2);
  EXPECT_EQ(test.a.positions_mm(0, 0), 3.0);
  EXPECT_THROW(split_pair(pair, 0), InvalidArgument);
  EXPECT_THROW(split_pair(pair, 5), InvalidArgument);
}

TEST(Evaluation, SettingsAreTheFourDecodersOfTheIssue) {
  ResponseOptions base;
  base.decoder.window = 7;
  base.trellis.rule = TrellisRule::Thesis;
  const auto settings = evaluation_settings(base, 2);
  ASSERT_EQ(settings.size(), 4u);
  EXPECT_EQ(settings[0].name, "standard");
  EXPECT_EQ(settings[0].options.decoder.kind, DecoderKind::Standard);
  EXPECT_EQ(settings[1].options.decoder.kind, DecoderKind::Windowed);
  EXPECT_EQ(settings[1].options.decoder.window, 7);
  EXPECT_FALSE(settings[2].options.decoder.latency_cap.has_value());
  EXPECT_EQ(settings[3].name, "online_cap2");
  EXPECT_EQ(settings[3].options.decoder.latency_cap, 2);
  for (const auto& s : settings) EXPECT_EQ(s.options.trellis.rule, TrellisRule::Thesis);
}

// A reaches out with its point "q" to B's point "p" in frames 0–19 of 100 (50 mm apart, else
// 850 mm); every other pair of points stays at least 700 mm apart.
TrainingPair reaching_pair() {
  TrainingPair pair;
  pair.a.point_names = pair.b.point_names = {"p", "q"};
  pair.a.positions_mm.resize(100, 6);
  pair.b.positions_mm.resize(100, 6);
  for (Eigen::Index t = 0; t < 100; ++t) {
    const double reach = t < 20 ? 950.0 : 150.0;  // A's q at x = reach; B's p at x = 1000
    pair.a.positions_mm.row(t) << 0.0, 1000.0 + static_cast<double>(t % 7), 0.0, reach, 1300.0, 0.0;
    pair.b.positions_mm.row(t) << 1000.0, 1300.0, 0.0, 1800.0, 1000.0, 0.0;
  }
  return pair;
}

TEST(Evaluation, ContactPointsAreThoseThatComeClosestInTraining) {
  DualHmmOptions options;
  options.hmm.states = 2;
  options.eigenspace.dims = 3;
  options.turned_copies = TurnedCopies::None;
  const DualHmm model = DualHmm::train({reaching_pair()}, options);
  const ContactPoints contact = contact_points(model);
  EXPECT_EQ(contact.a_point, "q");
  EXPECT_EQ(contact.b_point, "p");
  // The 10th percentile of 20 frames at 50 mm and 80 at 850 mm is 50 mm.
  EXPECT_NEAR(contact.training_distance_mm, 50.0, 1e-9);
  // Per frame: |(950, 1300) − (1000, 1300)| = 50, |(150, 1300) − (1000, 1300)| = 850.
  const TrainingPair pair = reaching_pair();
  const Eigen::VectorXd d = contact_distance_mm(pair.a, pair.b, contact);
  EXPECT_NEAR(d(0), 50.0, 1e-9);
  EXPECT_NEAR(d(50), 850.0, 1e-9);
  // A B that lets go (its p 500 mm further away) shows in the evaluation's contact distance.
  NamedPair test{"reach", pair};
  const PairEvaluation e = evaluate_pair(model, test, evaluation_settings(ResponseOptions{}));
  EXPECT_NEAR(e.truth_contact_mm(0), 50.0, 1e-9);
  ASSERT_EQ(e.decoders.front().error.contact_mm.size(), 100);
  MotionClip far = pair.b;
  far.positions_mm.col(0).array() += 500.0;
  EXPECT_NEAR(contact_distance_mm(pair.a, far, contact)(0), 550.0, 1e-9);
  const nlohmann::json j = evaluation_json(model, {e}, ResponseOptions{}, 1);
  EXPECT_EQ(j["contact"]["a_point"], "q");
  EXPECT_NEAR(j["contact"]["truth"]["within_100mm"].get<double>(), 0.2, 1e-12);
  MotionClip unnamed = pair.a;
  unnamed.point_names = {"x", "y"};
  EXPECT_THROW(contact_distance_mm(unnamed, pair.b, contact), InvalidArgument);
}

}  // namespace
}  // namespace duet
