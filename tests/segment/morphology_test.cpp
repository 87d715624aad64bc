// Grey-scale morphology and split points (thesis §7.2): erosion/opening against values worked
// by hand, the O(n) van Herk erosion against the O(nL) definition, the top-hat finding exactly the
// planted peaks of a hand-made curve, and the messages of bad parameters.
#include "duet/segment/morphology.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "duet/io/error.hpp"
#include "duet/segment/split_points.hpp"

namespace duet {
namespace {

Eigen::VectorXd vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values) v(i++) = x;
  return v;
}

const Eigen::VectorXd kCurve = vec({0, 3, 1, 4, 1, 0, 2});

// Hand computation, L = 3 (origin 1, window [t−1, t+1] clipped): erosion takes
// min(0,3)=0, min(0,3,1)=0, min(3,1,4)=1, min(1,4,1)=1, min(4,1,0)=0, min(1,0,2)=0, min(0,2)=0;
// dilating that over the same window gives 0,1,1,1,1,0,0; top-hat = f − opening.
TEST(Morphology, OddElementMatchesHandComputation) {
  EXPECT_EQ(erode(kCurve, 3), vec({0, 0, 1, 1, 0, 0, 0}));
  EXPECT_EQ(opening(kCurve, 3), vec({0, 1, 1, 1, 1, 0, 0}));
  EXPECT_EQ(top_hat(kCurve, 3), vec({0, 2, 0, 3, 0, 0, 2}));
}

// L = 2 (origin 0): erosion over [t, t+1] = 0,1,1,1,0,0,2 (the last window clipped to {2});
// dilation over the reflected [t−1, t] = 0,1,1,1,1,0,2.
TEST(Morphology, EvenElementMatchesHandComputation) {
  EXPECT_EQ(erode(kCurve, 2), vec({0, 1, 1, 1, 0, 0, 2}));
  EXPECT_EQ(dilate(erode(kCurve, 2), 2), vec({0, 1, 1, 1, 1, 0, 2}));
  EXPECT_EQ(opening(kCurve, 2), vec({0, 1, 1, 1, 1, 0, 2}));
}

TEST(Morphology, ElementOfOneIsTheIdentity) {
  EXPECT_EQ(erode(kCurve, 1), kCurve);
  EXPECT_EQ(dilate(kCurve, 1), kCurve);
  EXPECT_EQ(top_hat(kCurve, 1), Eigen::VectorXd::Zero(7));
}

// Property over random curves, every element length from 1 to n: the fast erosion and dilation
// equal the O(nL) definitions exactly (both only compare samples, so equality is exact), and the
// opening is anti-extensive and idempotent.
class MorphologyAgainstNaive : public ::testing::TestWithParam<int> {};

TEST_P(MorphologyAgainstNaive, FastEqualsDefinition) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(GetParam()));
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  const Eigen::Index n = GetParam();
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd f(n);
    for (Eigen::Index t = 0; t < n; ++t) f(t) = u(rng);
    for (int length = 1; length <= n; ++length) {
      ASSERT_EQ(erode(f, length), naive::erode(f, length)) << "L=" << length;
      ASSERT_EQ(dilate(f, length), naive::dilate(f, length)) << "L=" << length;
      const Eigen::VectorXd open = opening(f, length);
      ASSERT_TRUE((open.array() <= f.array()).all()) << "L=" << length;
      ASSERT_EQ(opening(open, length), open) << "L=" << length;
    }
  }
}
INSTANTIATE_TEST_SUITE_P(Lengths, MorphologyAgainstNaive, ::testing::Values(1, 2, 7, 16, 33));

TEST(Morphology, BadElementsGiveClearMessages) {
  try {
    erode(kCurve, 8);
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("longer than the curve (7 samples)"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(top_hat(kCurve, 0), InvalidArgument);
  Eigen::VectorXd bad = kCurve;
  bad(4) = std::nan("");
  try {
    opening(bad, 3);
    FAIL() << "no throw";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("sample 4"), std::string::npos) << e.what();
  }
}

// A slow sinusoid (amplitude 3, period 200 frames) with triangular bumps 5 frames wide planted at
// 40, 100 and 170 (heights 5, 8, 6). Over L = 15 frames the sinusoid curves by at most
// 3 (1 − cos(2π · 7 / 200)) ≈ 0.07, so the top-hat of the baseline stays far below H = 2 and each
// bump's apex stays the arg max of its run.
Eigen::VectorXd planted_curve() {
  const Eigen::Index n = 220;
  Eigen::VectorXd f(n);
  const double pi = std::acos(-1.0);
  for (Eigen::Index t = 0; t < n; ++t)
    f(t) = 3.0 * std::sin(2.0 * pi * static_cast<double>(t) / 200.0);
  const std::pair<Eigen::Index, double> bumps[] = {{40, 5.0}, {100, 8.0}, {170, 6.0}};
  for (const auto& [centre, height] : bumps) {
    for (Eigen::Index d = -2; d <= 2; ++d) {
      f(centre + d) += height * (1.0 - static_cast<double>(std::abs(d)) / 3.0);
    }
  }
  return f;
}

TEST(SplitPoints, TopHatFindsExactlyThePlantedPeaks) {
  SplitOptions options;
  options.element = 15;
  options.threshold = 2.0;
  const SplitResult r = find_split_points(planted_curve(), options);
  EXPECT_EQ(r.splits, (std::vector<Eigen::Index>{40, 100, 170}));
  ASSERT_EQ(r.parts.size(), 4u);
  EXPECT_EQ(r.parts[0].begin, 0);
  EXPECT_EQ(r.parts[0].end, 40);
  EXPECT_EQ(r.parts[3].begin, 170);
  EXPECT_EQ(r.parts[3].end, 220);
  // The default threshold (mean + 2 sd of the top-hat) also separates the bumps from the baseline.
  options.threshold.reset();
  EXPECT_EQ(find_split_points(planted_curve(), options).splits,
            (std::vector<Eigen::Index>{40, 100, 170}));
}

TEST(SplitPoints, MinimumDistanceKeepsTheHigherPeak) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(40);
  f(10) = 3.0;
  f(14) = 5.0;
  f(30) = 4.0;
  SplitOptions options;
  options.element = 3;
  options.threshold = 1.0;
  EXPECT_EQ(find_split_points(f, options).splits, (std::vector<Eigen::Index>{10, 14, 30}));
  options.min_distance = 10;
  EXPECT_EQ(find_split_points(f, options).splits, (std::vector<Eigen::Index>{14, 30}));
}

TEST(SplitPoints, NoPeakAboveTheThresholdSaysSoAndGivesTheMaximum) {
  SplitOptions options;
  options.element = 15;
  options.threshold = 50.0;
  try {
    find_split_points(planted_curve(), options);
    FAIL() << "no throw";
  } catch (const NumericalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no peak"), std::string::npos) << m;
    EXPECT_NE(m.find("maximum"), std::string::npos) << m;
  }
}

TEST(SplitPoints, BadOptionsAreAllListed) {
  SplitOptions options;
  options.element = 0;
  options.min_distance = 0;
  options.threshold = -1.0;
  EXPECT_TRUE(SplitOptions{}.problems().empty());
  EXPECT_EQ(options.problems().size(), 3u);
  try {
    find_split_points(planted_curve(), options);
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("split options: structuring element length must be ≥ 1 frame, got 0", 0), 0u)
        << m;
    EXPECT_NE(m.find("minimum distance"), std::string::npos) << m;
    EXPECT_NE(m.find("threshold"), std::string::npos) << m;
  }
  options = SplitOptions{};
  options.element = 300;
  EXPECT_THROW(find_split_points(planted_curve(), options), InvalidArgument);
}

}  // namespace
}  // namespace duet
