// The one number grammar of the text readers: a table of spellings worked out from the grammar
// by hand, then the same spellings through every reader (BVH, ASF/AMC, TRC, pose CSV, point
// text), which must agree with the table.
#include "duet/io/text_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "duet/io/asf_amc.hpp"
#include "duet/io/bvh.hpp"
#include "duet/io/error.hpp"
#include "duet/io/point_text.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/trc.hpp"

namespace duet {
namespace {

using text_table::NumberStatus;

struct Spelling {
  const char* text;
  NumberStatus status;
  double value;  // for kOk
};

const Spelling kSpellings[] = {
    {"1", NumberStatus::kOk, 1.0},
    {"+1", NumberStatus::kOk, 1.0},
    {"-1", NumberStatus::kOk, -1.0},
    {" 2.5\t", NumberStatus::kOk, 2.5},
    {"-.5", NumberStatus::kOk, -0.5},
    {"+2.", NumberStatus::kOk, 2.0},
    {"3e-4", NumberStatus::kOk, 3e-4},
    {"1E3", NumberStatus::kOk, 1000.0},
    {"-0", NumberStatus::kOk, 0.0},
    {"1e-400", NumberStatus::kOk, 0.0},  // below the smallest double: what the writer meant is 0
    {"1e400", NumberStatus::kNotFinite, 0.0},
    {"-1e400", NumberStatus::kNotFinite, 0.0},
    {"nan", NumberStatus::kNotFinite, 0.0},
    {"inf", NumberStatus::kNotFinite, 0.0},
    {"-Infinity", NumberStatus::kNotFinite, 0.0},
    {"+-1", NumberStatus::kNotANumber, 0.0},
    {"-+1", NumberStatus::kNotANumber, 0.0},
    {"++1", NumberStatus::kNotANumber, 0.0},
    {"--1", NumberStatus::kNotANumber, 0.0},
    {"0x10", NumberStatus::kNotANumber, 0.0},
    {"1,000", NumberStatus::kNotANumber, 0.0},
    {"1 2", NumberStatus::kNotANumber, 0.0},
    {"", NumberStatus::kNotANumber, 0.0},
    {"+", NumberStatus::kNotANumber, 0.0},
    {"-", NumberStatus::kNotANumber, 0.0},
    {".", NumberStatus::kNotANumber, 0.0},
    {"e5", NumberStatus::kNotANumber, 0.0},
    {"1e", NumberStatus::kNotANumber, 0.0},
    {"12abc", NumberStatus::kNotANumber, 0.0},
};

TEST(TextTableTest, ParseNumberFollowsTheGrammar) {
  for (const Spelling& s : kSpellings) {
    double value = 123.0;
    EXPECT_EQ(text_table::parse_number(s.text, value), s.status) << "'" << s.text << "'";
    if (s.status == NumberStatus::kOk) {
      EXPECT_EQ(value, s.value) << "'" << s.text << "'";
    }
    EXPECT_EQ(text_table::finite_number(s.text).has_value(), s.status == NumberStatus::kOk);
  }
  double value = 0.0;
  ASSERT_EQ(text_table::parse_number("-inf", value), NumberStatus::kNotFinite);
  EXPECT_EQ(value, -std::numeric_limits<double>::infinity());
}

TEST(TextTableTest, ParseIntegerTakesASignButNoPointOrSecondSign) {
  EXPECT_EQ(text_table::parse_integer("12"), 12);
  EXPECT_EQ(text_table::parse_integer("+3"), 3);
  EXPECT_EQ(text_table::parse_integer(" -4 "), -4);
  EXPECT_FALSE(text_table::parse_integer("+-4"));
  EXPECT_FALSE(text_table::parse_integer("1.0"));
  EXPECT_FALSE(text_table::parse_integer("1e2"));
  EXPECT_FALSE(text_table::parse_integer("99999999999999999999"));
  EXPECT_FALSE(text_table::parse_integer(""));
}

// Each reader, given a file with one coordinate spelled `number`, returns that coordinate (or
// throws ParseError, or reads it as a gap: NaN).
using Reader = std::function<double(const std::string& number)>;

double read_bvh_value(const std::string& number) {
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n"
      "  End Site\n  {\n    OFFSET 0 10 0\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n" +
      number + " 0 0\n";
  ReadOptions options;
  options.mm_per_unit = 1.0;
  std::vector<std::string> warnings;
  return parse_bvh(text, "n.bvh", options, warnings).channel_values(0, 0);
}

double read_amc_value(const std::string& number) {
  const std::string asf =
      ":version 1.10\n:units\n  angle deg\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n"
      "  position 0 0 0\n  orientation 0 0 0\n:bonedata\n  begin\n    id 1\n    name a\n"
      "    direction 0 1 0\n    length 2\n    axis 0 0 0 XYZ\n    dof rx\n  end\n:hierarchy\n"
      "  begin\n    root a\n  end\n";
  std::vector<std::string> warnings;
  const Skeleton skeleton = parse_asf(asf, "n.asf", {}, warnings, nullptr);
  const std::string amc = ":FULLY-SPECIFIED\n:DEGREES\n1\nroot " + number + " 0 0 0 0 0\na 0\n";
  return parse_amc(amc, "n.amc", skeleton, 1.0, {}, warnings).channel_values(0, 0);
}

double read_trc_value(const std::string& number) {
  const std::string text =
      "PathFileType\t4\t(X/Y/Z)\tn.trc\n"
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
      "OrigNumFrames\n"
      "60\t60\t1\t1\tmm\t60\t1\t1\n"
      "Frame#\tTime\tA\t\t\n"
      "\t\tX1\tY1\tZ1\n"
      "\n"
      "1\t0\t" +
      number + "\t0\t0\n";
  std::vector<std::string> warnings;
  return parse_trc(text, "n.trc", {}, warnings).positions_mm(0, 0);
}

double read_pose_csv_value(const std::string& number) {
  const std::string text = "frame,time_s,a_x,a_y,a_z\n0,0," + number + ",0,0\n";
  std::vector<std::string> warnings;
  return parse_pose_csv(text, "n.csv", {}, warnings).positions_mm(0, 0);
}

double read_point_text_value(const std::string& number) {
  std::vector<std::string> warnings;
  return parse_point_text(number + " 0 0\n", "n.txt", "xyz*", {}, {}, warnings).positions_mm(0, 0);
}

TEST(TextTableTest, EveryTextReaderReadsNumbersByTheOneGrammar) {
  const std::pair<const char*, Reader> readers[] = {
      {"bvh", read_bvh_value},
      {"amc", read_amc_value},
      {"trc", read_trc_value},
      {"pose csv", read_pose_csv_value},
      {"point text", read_point_text_value},
  };
  for (const auto& [name, read] : readers) {
    for (const Spelling& s : kSpellings) {
      const std::string text = text_table::trim(s.text) == s.text ? s.text : "";
      // Fields the readers split on white space cannot hold white space or be empty.
      if (text.empty() || text.find(' ') != std::string::npos) continue;
      if (s.status == NumberStatus::kOk) {
        try {
          EXPECT_EQ(read(text), s.value) << name << " '" << text << "'";
        } catch (const Error& e) {
          ADD_FAILURE() << name << " refused '" << text << "': " << e.what();
        }
      } else if (s.status == NumberStatus::kNotANumber) {
        EXPECT_THROW(read(text), ParseError) << name << " '" << text << "'";
      } else {
        // Not finite: an error, or (pose CSV, point text, TRC) a gap where the format has them.
        try {
          EXPECT_TRUE(std::isnan(read(text))) << name << " '" << text << "'";
        } catch (const ParseError&) {
        }
      }
    }
  }
}

}  // namespace
}  // namespace duet
