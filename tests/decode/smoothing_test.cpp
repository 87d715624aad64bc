// The moving average against hand-computed values (an impulse through 1-2-3-2-1, centred and
// causal), its edges, and streaming = batch.
#include "duet/decode/smoothing.hpp"

#include <gtest/gtest.h>

#include "duet/io/error.hpp"

namespace duet {
namespace {

Eigen::MatrixXd impulse() {
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(7, 1);
  x(3, 0) = 6.0;
  return x;
}

// Tolerance 1e-12: a handful of additions and one division of small integers.
TEST(Smoothing, CentredImpulseByHand) {
  const Eigen::MatrixXd y = smooth_frames(impulse());
  // t = 0: taps on frames 0..2 (weights 3, 2, 1), none hits the impulse → 0.
  // t = 1: frames 0..3, weights 2, 3, 2, 1 → 1·6 / 8.   t = 2: all five taps → 2·6 / 9.
  // t = 3: 3·6 / 9.  Symmetric after.
  const double expected[7] = {0.0, 6.0 / 8.0, 12.0 / 9.0, 18.0 / 9.0, 12.0 / 9.0, 6.0 / 8.0, 0.0};
  for (int t = 0; t < 7; ++t) EXPECT_NEAR(y(t, 0), expected[t], 1e-12) << t;
}

TEST(Smoothing, CausalImpulseByHand) {
  SmoothingOptions options;
  options.causal = true;
  const Eigen::MatrixXd y = smooth_frames(impulse(), options);
  // Taps 1, 2, 3 on t − 2, t − 1, t: t = 3 → 3·6 / 6, t = 4 → 2·6 / 6, t = 5 → 1·6 / 6.
  const double expected[7] = {0.0, 0.0, 0.0, 3.0, 2.0, 1.0, 0.0};
  for (int t = 0; t < 7; ++t) EXPECT_NEAR(y(t, 0), expected[t], 1e-12) << t;
  EXPECT_EQ(smoothing_lookahead(options), 0);
}

TEST(Smoothing, ConstantStaysConstantAndStreamingEqualsBatch) {
  Eigen::MatrixXd x(9, 2);
  for (int t = 0; t < 9; ++t) x.row(t) << 5.0, t * t;
  x.col(0).setConstant(5.0);
  const Eigen::MatrixXd y = smooth_frames(x);
  for (int t = 0; t < 9; ++t) EXPECT_NEAR(y(t, 0), 5.0, 1e-12);
  MovingAverage filter(SmoothingOptions{});
  int out = 0;
  for (int t = 0; t < 9; ++t) {
    auto r = filter.push(x.row(t).transpose());
    if (t < 2) {
      EXPECT_FALSE(r.has_value()) << "look-ahead of 2 frames";
    } else {
      ASSERT_TRUE(r.has_value());
      EXPECT_EQ(*r, y.row(out++).transpose());  // bit-identical: the same filter
    }
  }
  for (const auto& r : filter.finish()) EXPECT_EQ(r, y.row(out++).transpose());
  EXPECT_EQ(out, 9);
}

TEST(Smoothing, BadWeightsListEveryProblem) {
  const SmoothingOptions bad{{1.0, -2.0}, false};
  const std::vector<std::string> p = bad.problems();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NE(p[0].find("odd number"), std::string::npos) << p[0];
  EXPECT_EQ(p[1], "weight 1 must be ≥ 0, got -2");
  try {
    bad.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "invalid smoothing options: " + p[0] + "; " + p[1]);
  }
  EXPECT_THROW((SmoothingOptions{{}, false}.validate()), InvalidArgument);
  EXPECT_THROW(MovingAverage(SmoothingOptions{{0.0, 0.0, 1.0}, true}), InvalidArgument);
}

}  // namespace
}  // namespace duet
