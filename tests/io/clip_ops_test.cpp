// Clip operations against closed forms: linear motion resamples exactly, planted gaps fill
// with the straight line, a hand-made clip facing +X normalises to the origin facing +Z.
#include "duet/io/clip_ops.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "duet/io/error.hpp"

namespace duet {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// Every coordinate c moves linearly: value = c + (c + 1) · t  (t in seconds).
MotionClip linear_clip(double fps, Eigen::Index frames, Eigen::Index points) {
  MotionClip clip;
  for (Eigen::Index p = 0; p < points; ++p) clip.point_names.push_back(fmt::format("p{}", p));
  clip.fps = fps;
  clip.positions_mm.resize(frames, 3 * points);
  for (Eigen::Index f = 0; f < frames; ++f) {
    for (Eigen::Index c = 0; c < 3 * points; ++c) {
      clip.positions_mm(f, c) = static_cast<double>(c) + static_cast<double>(c + 1) * f / fps;
    }
  }
  return clip;
}

class ResampleLinear : public ::testing::TestWithParam<std::pair<double, double>> {};

TEST_P(ResampleLinear, MatchesClosedForm) {
  const auto [source_fps, target_fps] = GetParam();
  const MotionClip clip = linear_clip(source_fps, 101, 2);
  const MotionClip out = resample(clip, target_fps);
  const double span = 100.0 / source_fps;
  EXPECT_EQ(out.fps, target_fps);
  EXPECT_EQ(out.frames(), static_cast<Eigen::Index>(std::floor(span * target_fps + 1e-9)) + 1);
  for (Eigen::Index k = 0; k < out.frames(); ++k) {
    const double t = static_cast<double>(k) / target_fps;
    for (Eigen::Index c = 0; c < 6; ++c) {
      // Interpolation of a straight line is exact up to a few ulps of values ≤ ~30.
      EXPECT_NEAR(out.positions_mm(k, c), static_cast<double>(c) + static_cast<double>(c + 1) * t,
                  1e-12);
    }
  }
}
INSTANTIATE_TEST_SUITE_P(Rates, ResampleLinear,
                         ::testing::Values(std::pair{120.0, 30.0}, std::pair{100.0, 30.0},
                                           std::pair{30.0, 120.0}, std::pair{29.97, 25.0},
                                           std::pair{60.0, 60.0}));

TEST(Resample, From120To30KeepsEveryFourthFrameBitForBit) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 500.0);
  MotionClip clip;
  clip.point_names = {"a", "b"};
  clip.fps = 120.0;
  clip.positions_mm = Eigen::MatrixXd::NullaryExpr(303, 6, [&] { return normal(rng); });
  const MotionClip out = resample(clip, 30.0);
  ASSERT_EQ(out.frames(), 76);  // frames 0, 4, …, 300
  for (Eigen::Index k = 0; k < out.frames(); ++k) {
    EXPECT_EQ(out.positions_mm.row(k), clip.positions_mm.row(4 * k)) << k;
  }
}

TEST(Resample, SampleNextToNanIsNan) {
  MotionClip clip = linear_clip(100.0, 21, 1);
  clip.positions_mm(7, 0) = kNan;
  // Output frames sit at source positions 0, 3.33, 6.67, 10, …: only 6.67 touches frame 7.
  const MotionClip out = resample(clip, 30.0);
  for (Eigen::Index k = 0; k < out.frames(); ++k) {
    EXPECT_EQ(std::isnan(out.positions_mm(k, 0)), k == 2) << k;
  }
}

TEST(Resample, RejectsBadRateAndEmptyClip) {
  EXPECT_THROW(resample(linear_clip(30, 5, 1), 0.0), InvalidArgument);
  EXPECT_THROW(resample(linear_clip(30, 5, 1), -30.0), InvalidArgument);
  EXPECT_THROW(resample(linear_clip(30, 0, 1), 30.0), InvalidArgument);
}

TEST(Gaps, PlantedGapFillsWithTheStraightLineAndEdgesHold) {
  MotionClip clip = linear_clip(30.0, 12, 2);
  const MotionClip truth = clip;
  for (Eigen::Index f = 3; f <= 6; ++f) clip.positions_mm(f, 4) = kNan;  // point p1, y only
  clip.positions_mm.block(0, 0, 2, 3).setConstant(kNan);                 // p0 at the start
  clip.positions_mm(11, 2) = kNan;                                       // p0 at the end

  const GapReport found = find_gaps(clip);
  ASSERT_EQ(found.gaps.size(), 3u);
  EXPECT_EQ(found.gaps[0].point, "p0");
  EXPECT_EQ(found.gaps[0].first_frame, 0);
  EXPECT_EQ(found.gaps[0].last_frame, 1);
  EXPECT_TRUE(found.gaps[0].at_edge);
  EXPECT_TRUE(found.gaps[1].at_edge);
  EXPECT_EQ(found.gaps[2].point, "p1");
  EXPECT_FALSE(found.gaps[2].at_edge);

  const GapReport filled = fill_gaps(clip);
  EXPECT_EQ(filled.filled_samples, 2 + 1 + 4);
  EXPECT_TRUE(clip.positions_mm.allFinite());
  // The motion is linear, so the interpolation between frames 2 and 7 is the motion itself.
  for (Eigen::Index f = 3; f <= 6; ++f) {
    EXPECT_NEAR(clip.positions_mm(f, 4), truth.positions_mm(f, 4), 1e-12);
    const double by_hand = truth.positions_mm(2, 4) +
                           (truth.positions_mm(7, 4) - truth.positions_mm(2, 4)) * (f - 2) / 5.0;
    EXPECT_NEAR(clip.positions_mm(f, 4), by_hand, 1e-12);
  }
  EXPECT_EQ(clip.point(0, 0), truth.point(2, 0));    // held from frame 2
  EXPECT_EQ(clip.point(11, 0), truth.point(10, 0));  // held from frame 10
  EXPECT_TRUE(find_gaps(clip).empty());
}

TEST(Gaps, PointMissingEverywhereIsANumericalError) {
  MotionClip clip = linear_clip(30.0, 4, 2);
  clip.positions_mm.col(3).setConstant(kNan);
  EXPECT_THROW(fill_gaps(clip), NumericalError);
}

// A person at (500, 900, −300) facing +X: with Y up, their left is up × forward = −Z.
MotionClip facing_plus_x() {
  MotionClip clip;
  clip.point_names = {"Hips", "LeftUpLeg", "RightUpLeg", "Nose"};
  clip.fps = 30;
  clip.positions_mm.resize(2, 12);
  clip.positions_mm.row(0) << 500, 900, -300, 500, 850, -400, 500, 850, -200, 650, 1600, -300;
  clip.positions_mm.row(1) = clip.positions_mm.row(0);
  clip.positions_mm.row(1)(0) += 10;
  return clip;
}

TEST(Normalise, HandMadeClipEndsAtOriginFacingPlusZ) {
  const MotionClip clip = facing_plus_x();
  const SceneTransform t = normalising_transform(clip);
  const MotionClip out = transformed(clip, t);
  // 1e-9 mm: a rotation by exactly −90° computed through atan2/cos/sin.
  EXPECT_NEAR((out.point(0, 0) - Eigen::Vector3d(0, 900, 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((out.point(0, 3) - Eigen::Vector3d(0, 1600, 150)).norm(), 0.0,
              1e-9);                                                                // nose in front
  EXPECT_NEAR((out.point(0, 1) - Eigen::Vector3d(100, 850, 0)).norm(), 0.0, 1e-9);  // left is +X
  // The root's later step along the old +X is a step forward (+Z).
  EXPECT_NEAR((out.point(1, 0) - Eigen::Vector3d(0, 900, 10)).norm(), 0.0, 1e-9);
  const MotionClip back = transformed(out, t.inverse());
  EXPECT_LT((back.positions_mm - clip.positions_mm).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Normalise, PartnerTransformedAlikeKeepsDistances) {
  const MotionClip a = facing_plus_x();
  MotionClip b = a;
  b.positions_mm.array() += 1234.5;
  b.positions_mm.col(1).array() -= 1234.5;  // same height
  const SceneTransform t = normalising_transform(a);
  const MotionClip a2 = transformed(a, t);
  const MotionClip b2 = transformed(b, t);
  for (Eigen::Index f = 0; f < a.frames(); ++f) {
    for (Eigen::Index p = 0; p < a.points(); ++p) {
      for (Eigen::Index q = 0; q < b.points(); ++q) {
        EXPECT_NEAR((a2.point(f, p) - b2.point(f, q)).norm(),
                    (a.point(f, p) - b.point(f, q)).norm(), 1e-9);
      }
    }
  }
}

TEST(Normalise, UnknownNamesAndDegenerateFacing) {
  MotionClip clip = facing_plus_x();
  clip.point_names = {"w", "x", "y", "z"};
  EXPECT_THROW(normalising_transform(clip), InvalidArgument);
  EXPECT_THROW(normalising_transform(clip, "w", "x", "nope"), InvalidArgument);
  clip.positions_mm.block(0, 3, 2, 3) = clip.positions_mm.block(0, 6, 2, 3);  // left == right
  EXPECT_THROW(normalising_transform(clip, "w", "x", "y"), NumericalError);
}

TEST(Slice, KeepsTheRange) {
  const MotionClip clip = linear_clip(30.0, 10, 1);
  const MotionClip s = slice_frames(clip, 2, 3);
  EXPECT_EQ(s.frames(), 3);
  EXPECT_EQ(s.positions_mm.row(0), clip.positions_mm.row(2));
  EXPECT_EQ(slice_frames(clip, 4).frames(), 6);
  EXPECT_THROW(slice_frames(clip, 8, 5), InvalidArgument);
  EXPECT_THROW(slice_frames(clip, -1), InvalidArgument);
}

TEST(SelectPoints, TakesTheNamedPointsInTheOrderAsked) {
  MotionClip clip;
  clip.point_names = {"a", "b", "c"};
  clip.fps = 24.0;
  clip.positions_mm.resize(2, 9);
  for (Eigen::Index c = 0; c < 9; ++c) {
    clip.positions_mm(0, c) = static_cast<double>(c);
    clip.positions_mm(1, c) = 100.0 + static_cast<double>(c);
  }
  const MotionClip picked = select_points(clip, {"c", "a"}, "clip.csv");
  EXPECT_EQ(picked.point_names, (std::vector<std::string>{"c", "a"}));
  EXPECT_EQ(picked.fps, 24.0);
  ASSERT_EQ(picked.positions_mm.cols(), 6);
  // c is columns 6..8 of the source, a columns 0..2.
  EXPECT_EQ(picked.positions_mm(0, 0), 6.0);
  EXPECT_EQ(picked.positions_mm(1, 2), 108.0);
  EXPECT_EQ(picked.positions_mm(1, 3), 100.0);
  try {
    select_points(clip, {"a", "z"}, "clip.csv");
    FAIL() << "a missing point was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "clip.csv: has no point 'z' (the model's point 2 of 2)");
  }
}

}  // namespace
}  // namespace duet
