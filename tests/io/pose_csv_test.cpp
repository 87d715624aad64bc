// Pose CSV: exact round trips, header validation, row errors with their line numbers.
#include "duet/io/pose_csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "duet/io/error.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

MotionClip parse(const std::string& text, bool lenient = false) {
  ReadOptions options;
  options.lenient = lenient;
  std::vector<std::string> warnings;
  return parse_pose_csv(text, "test.csv", options, warnings);
}

// Values chosen to need all 17 significant digits, signs, exponents and subnormals.
MotionClip awkward_clip(double fps) {
  MotionClip clip;
  clip.point_names = {"Hips", "Left_Toe", "p3"};
  clip.fps = fps;
  clip.positions_mm.resize(4, 9);
  const double values[] = {0.1,
                           -0.30000000000000004,
                           1e-300,
                           123456789.12345678,
                           -2.5e17,
                           1.0 / 3.0,
                           std::numbers::pi,
                           -0.0,
                           6.02214076e23,
                           5e-324,
                           -1e-5,
                           1234.5};
  for (Eigen::Index i = 0; i < clip.positions_mm.size(); ++i) {
    clip.positions_mm.data()[i] = values[i % 12] * static_cast<double>(1 + i / 12);
  }
  clip.positions_mm(2, 4) = std::numeric_limits<double>::quiet_NaN();  // a gap survives too
  return clip;
}

class PoseCsvRoundTrip : public ::testing::TestWithParam<double> {};

TEST_P(PoseCsvRoundTrip, IsExact) {
  const MotionClip clip = awkward_clip(GetParam());
  const MotionClip back = parse(format_pose_csv(clip));
  EXPECT_EQ(back.point_names, clip.point_names);
  EXPECT_EQ(back.fps, clip.fps);  // snapped rate comes back exactly
  ASSERT_EQ(back.positions_mm.rows(), clip.positions_mm.rows());
  for (Eigen::Index i = 0; i < clip.positions_mm.size(); ++i) {
    const double a = clip.positions_mm.data()[i];
    const double b = back.positions_mm.data()[i];
    if (std::isnan(a)) {
      EXPECT_TRUE(std::isnan(b)) << i;
    } else {
      // Bit equality (also distinguishes -0.0 from 0.0).
      EXPECT_EQ(std::signbit(a), std::signbit(b)) << i;
      EXPECT_EQ(a, b) << i;
    }
  }
}
INSTANTIATE_TEST_SUITE_P(Rates, PoseCsvRoundTrip,
                         ::testing::Values(30.0, 120.0, 29.97, 7.0, 1000.0));

TEST(PoseCsv, FileRoundTripThroughWriter) {
  test::TempDir dir;
  const MotionClip clip = awkward_clip(120.0);
  write_pose_csv(dir / "a.csv", clip);
  std::vector<std::string> warnings;
  const MotionClip back = read_pose_csv(dir / "a.csv", {}, warnings);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(format_pose_csv(back), format_pose_csv(clip));
}

TEST(PoseCsv, HeaderAndRowFormat) {
  EXPECT_EQ(format_pose_csv_header({"a", "b"}), "frame,time_s,a_x,a_y,a_z,b_x,b_y,b_z\n");
  Eigen::VectorXd pose(3);
  pose << 1.5, -2, 1e-7;
  EXPECT_EQ(format_pose_csv_row(3, 0.1, pose), "3,0.1,1.5,-2,1e-07\n");
}

TEST(PoseCsv, ReadsHandWrittenFileWithCrlfAndScale) {
  ReadOptions options;
  options.mm_per_unit = 10.0;  // the file is in cm
  std::vector<std::string> warnings;
  const MotionClip clip = parse_pose_csv(
      "frame,time_s,a_x,a_y,a_z\r\n0,0,1,2,3\r\n1,0.5,,nan,-4\r\n", "x.csv", options, warnings);
  EXPECT_EQ(clip.fps, 2.0);
  EXPECT_EQ(clip.point(0, 0), Eigen::Vector3d(10, 20, 30));
  EXPECT_TRUE(std::isnan(clip.positions_mm(1, 0)));
  EXPECT_TRUE(std::isnan(clip.positions_mm(1, 1)));
  EXPECT_EQ(clip.positions_mm(1, 2), -40.0);
}

TEST(PoseCsv, OneFrameAssumes30FpsWithWarning) {
  std::vector<std::string> warnings;
  const MotionClip clip =
      parse_pose_csv("frame,time_s,a_x,a_y,a_z\n0,0,1,2,3\n", "one.csv", {}, warnings);
  EXPECT_EQ(clip.frames(), 1);
  EXPECT_EQ(clip.fps, 30.0);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("one.csv"), std::string::npos);
}

struct BadCase {
  const char* name;
  const char* text;
  std::int64_t line;
  const char* message_part;
  bool lenient_could_read;
};
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class PoseCsvBad : public ::testing::TestWithParam<BadCase> {};

TEST_P(PoseCsvBad, ThrowsParseErrorWithLine) {
  const BadCase& c = GetParam();
  try {
    parse(c.text);
    FAIL() << "no error for " << c.name;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), "test.csv");
    ASSERT_TRUE(e.where().line.has_value());
    EXPECT_EQ(*e.where().line, c.line);
    EXPECT_NE(std::string(e.what()).find(c.message_part), std::string::npos) << e.what();
    EXPECT_EQ(e.lenient_could_read(), c.lenient_could_read);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, PoseCsvBad,
    ::testing::Values(
        BadCase{"empty", "", 1, "empty file", false},
        BadCase{"no_frame_column", "time_s,a_x,a_y,a_z\n0,1,2,3\n", 1, "frame,time_s", false},
        BadCase{"swapped_suffix", "frame,time_s,a_x,a_z,a_y\n", 1, "'<point>_y', got 'a_z'", false},
        BadCase{"not_a_suffix", "frame,time_s,a_x,a_y,a_w\n", 1, "'<point>_z'", false},
        BadCase{"mixed_names", "frame,time_s,a_x,b_y,a_z\n", 1, "'a_y', got 'b_y'", false},
        BadCase{"incomplete_triple", "frame,time_s,a_x,a_y\n", 1, "3 columns", false},
        BadCase{"duplicate_point", "frame,time_s,a_x,a_y,a_z,a_x,a_y,a_z\n", 1, "'a' appears twice",
                false},
        BadCase{"short_row_inside", "frame,time_s,a_x,a_y,a_z\n0,0,1,2\n1,1,1,2,3\n", 2,
                "expected 5 fields, got 4", false},
        BadCase{"long_row", "frame,time_s,a_x,a_y,a_z\n0,0,1,2,3,4\n", 2,
                "expected 5 fields, got 6", false},
        BadCase{"cut_last_row", "frame,time_s,a_x,a_y,a_z\n0,0,1,2,3\n1,1,1,2\n", 3,
                "expected 5 fields, got 4", true},
        BadCase{"non_numeric", "frame,time_s,a_x,a_y,a_z\n0,0,1,x2,3\n", 2, "got 'x2'", false},
        BadCase{"infinite", "frame,time_s,a_x,a_y,a_z\n0,0,1,inf,3\n", 2, "got 'inf'", false},
        BadCase{"time_not_increasing", "frame,time_s,a_x,a_y,a_z\n0,0,1,2,3\n1,0,1,2,3\n", 3,
                "time_s to increase", false},
        BadCase{"frame_numbers_skip", "frame,time_s,a_x,a_y,a_z\n0,0,1,2,3\n2,1,1,2,3\n", 3,
                "expected frame number 1", true},
        BadCase{"fractional_frame", "frame,time_s,a_x,a_y,a_z\n0.5,0,1,2,3\n", 2, "integer frame",
                false}));

TEST(PoseCsv, LenientDropsCutRowAndRenumbers) {
  ReadOptions options;
  options.lenient = true;
  std::vector<std::string> warnings;
  const MotionClip clip =
      parse_pose_csv("frame,time_s,a_x,a_y,a_z\n5,0,1,2,3\n6,0.25,1,2,3\n7,0.5,1,2\n", "cut.csv",
                     options, warnings);
  EXPECT_EQ(clip.frames(), 2);
  EXPECT_EQ(clip.fps, 4.0);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("cut.csv:4"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[1].find("renumbered"), std::string::npos) << warnings[1];
}

TEST(PoseCsv, FixtureFilesRead) {
  for (const auto& entry : std::filesystem::directory_iterator(test::fixtures_dir() / "csv")) {
    std::vector<std::string> warnings;
    const MotionClip clip = read_pose_csv(entry.path(), {}, warnings);
    EXPECT_GT(clip.frames(), 0) << entry.path();
    validate(clip, entry.path().string());
  }
}

}  // namespace
}  // namespace duet
