// Point text: the column spec grammar, rates from dt / t, cut lines strict and lenient.
#include "duet/io/point_text.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "duet/io/error.hpp"

namespace duet {
namespace {

MotionClip parse(const std::string& text, const std::string& spec,
                 const std::vector<std::string>& names = {}, bool lenient = false,
                 std::vector<std::string>* warnings_out = nullptr) {
  ReadOptions options;
  options.lenient = lenient;
  std::vector<std::string> warnings;
  MotionClip clip = parse_point_text(text, "pts.txt", spec, names, options, warnings);
  if (warnings_out) *warnings_out = warnings;
  return clip;
}

TEST(PointText, DefaultSpecReadsDtAndCountedPoints) {
  // dt 0.04, 0.05, 0.05 → median 0.05 → 20 fps exactly (1 / 0.05 = 20).
  std::vector<std::string> warnings;
  const MotionClip clip =
      parse("0.04 2 1 2 3 4 5 6\n0.05 2 7 8 9 10 11 12\n0.05 2 13 14 15 16 17 18\n",
            std::string(kDefaultPointTextSpec), {}, false, &warnings);
  EXPECT_EQ(clip.point_names, (std::vector<std::string>{"p1", "p2"}));
  EXPECT_EQ(clip.frames(), 3);
  EXPECT_DOUBLE_EQ(clip.fps, 20.0);  // 1/0.05 rounds once
  EXPECT_EQ(clip.point(1, 1), Eigen::Vector3d(10, 11, 12));
  ASSERT_EQ(warnings.size(), 1u);  // the jitter note: 40 vs 50 ms
  EXPECT_NE(warnings[0].find("median"), std::string::npos);
}

TEST(PointText, NamedPointsTimeAndSkip) {
  ReadOptions options;
  options.mm_per_unit = 1000.0;  // metres
  std::vector<std::string> warnings;
  const MotionClip clip = parse_point_text("# comment\n0.0 99 1 2 3\n\n0.5 99 4 5 6\n", "m.txt",
                                           "t skip xyz:wrist", {}, options, warnings);
  EXPECT_EQ(clip.point_names, std::vector<std::string>{"wrist"});
  EXPECT_EQ(clip.fps, 2.0);
  EXPECT_EQ(clip.point(1, 0), Eigen::Vector3d(4000, 5000, 6000));
  EXPECT_TRUE(warnings.empty());
}

TEST(PointText, RestWithoutCountTakesNamesAndKeepsNan) {
  const MotionClip clip = parse("xyz is fine: 1 2 3 4 5 6\n", "skip skip skip xyz*",
                                {"a", "b"});  // 3 text fields skipped
  EXPECT_EQ(clip.point_names, (std::vector<std::string>{"a", "b"}));
  const MotionClip gap = parse("1 nan 3 4 5 6\n1 2 3 4 5 6\n", "xyz*");
  EXPECT_TRUE(std::isnan(gap.positions_mm(0, 1)));
  EXPECT_EQ(gap.fps, 30.0);  // no time column: assumed
}

TEST(PointText, BadSpecsThrowInvalidArgument) {
  for (const char* spec : {"", "dt t xyz*", "xyz* dt", "dt n", "dt wat xyz*", "n n xyz*"}) {
    EXPECT_THROW(parse("1 1 1 1 1\n", spec), InvalidArgument) << spec;
  }
  EXPECT_THROW(parse("0.1 2 1 2 3 4 5 6\n", "dt n xyz*", {"only_one"}), InvalidArgument);
}

struct BadLine {
  const char* name;
  const char* text;
  std::int64_t line;
  const char* message_part;
  bool lenient_could_read;
};
void PrintTo(const BadLine& c, std::ostream* os) { *os << c.name; }
class PointTextBad : public ::testing::TestWithParam<BadLine> {};

TEST_P(PointTextBad, ThrowsWithLine) {
  const BadLine& c = GetParam();
  try {
    parse(c.text, "dt n xyz*");
    FAIL() << c.name;
  } catch (const ParseError& e) {
    ASSERT_TRUE(e.where().line);
    EXPECT_EQ(*e.where().line, c.line);
    EXPECT_NE(std::string(e.what()).find(c.message_part), std::string::npos) << e.what();
    EXPECT_EQ(e.lenient_could_read(), c.lenient_could_read);
  }
}
INSTANTIATE_TEST_SUITE_P(
    Cases, PointTextBad,
    ::testing::Values(
        BadLine{"empty", "\n\n", 1, "got none", false},
        BadLine{"cut_last", "0.1 1 1 2 3\n0.1 1 1 2\n", 2, "expected 5 fields, got 4", true},
        BadLine{"short_middle", "0.1 1 1 2 3\n0.1 1 1 2\n0.1 1 1 2 3\n", 2,
                "expected 5 fields, got 4", false},
        BadLine{"count_changes", "0.1 1 1 2 3\n0.1 2 1 2 3\n", 2, "expected n = 1", false},
        BadLine{"bad_count", "0.1 x 1 2 3\n", 1, "point count", false},
        BadLine{"zero_dt", "0.1 1 1 2 3\n0 1 1 2 3\n", 2, "positive dt", false},
        BadLine{"negative_dt", "-0.1 1 1 2 3\n", 1, "positive dt", false},
        BadLine{"inf_coordinate", "0.1 1 1 inf 3\n", 1, "got 'inf'", false},
        BadLine{"text_coordinate", "0.1 1 1 two 3\n", 1, "got 'two'", false}));

TEST(PointText, LenientDropsCutLastLine) {
  std::vector<std::string> warnings;
  const MotionClip clip =
      parse("0.1 1 1 2 3\n0.1 1 1 2 3\n0.1 1 1\n", "dt n xyz*", {}, true, &warnings);
  EXPECT_EQ(clip.frames(), 2);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("pts.txt:3"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("expected 5 fields, got 3"), std::string::npos) << warnings[0];
}

}  // namespace
}  // namespace duet
