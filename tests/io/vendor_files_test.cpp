// Files as major vendors' software writes them, read by default (no --lenient): the C3D
// fixtures of tests/data/c3d/ and the values in them, both written by
// tests/reference/c3d_vendor_fixtures.py from the C3D specification's byte layout (no C3D
// library, nothing shared with duet's reader); a TRC with repeated marker names; and the rule
// that makes repeated names unique.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "duet/io/c3d.hpp"
#include "duet/io/error.hpp"
#include "duet/io/motion_file.hpp"
#include "duet/io/trc.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

const nlohmann::json& reference() {
  static const nlohmann::json json = [] {
    std::ifstream in(test::reference_dir() / "c3d_vendor_fixtures.json");
    return nlohmann::json::parse(in);
  }();
  return json;
}

std::vector<std::uint8_t> file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool contains(const std::vector<std::string>& warnings, const std::string& text) {
  for (const auto& w : warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

/// What each fixture must warn about (beyond naming the file), or "" for a clean read.
struct VendorCase {
  std::string file;
  std::string warning;
};

class VendorC3d : public ::testing::TestWithParam<VendorCase> {};

TEST_P(VendorC3d, ReadsByDefaultWithTheScriptsValues) {
  const auto& [file, warning] = GetParam();
  const nlohmann::json& expected = reference().at(file);
  const auto path = test::fixtures_dir() / "c3d" / file;
  const LoadedMotion loaded = read_motion(path);  // default options: no --lenient
  const MotionClip& clip = loaded.clip;
  EXPECT_EQ(clip.point_names, expected.at("point_names").get<std::vector<std::string>>());
  EXPECT_EQ(clip.fps, expected.at("fps").get<double>());
  const auto& rows = expected.at("positions_mm");
  ASSERT_EQ(clip.frames(), static_cast<Eigen::Index>(rows.size()));
  ASSERT_EQ(static_cast<std::size_t>(clip.frames()), expected.at("frames").get<std::size_t>());
  for (Eigen::Index f = 0; f < clip.frames(); ++f) {
    const auto& row = rows[static_cast<std::size_t>(f)];
    ASSERT_EQ(clip.positions_mm.cols(), static_cast<Eigen::Index>(row.size()));
    for (Eigen::Index c = 0; c < clip.positions_mm.cols(); ++c) {
      const auto& value = row[static_cast<std::size_t>(c)];
      if (value.is_null()) {
        EXPECT_TRUE(std::isnan(clip.positions_mm(f, c))) << file << " frame " << f << " col " << c;
      } else {
        // Exact: every stored value is a float or an int16 × 0.25, and the units are powers
        // of ten only where the values stay exact (cm × 10 of multiples of 0.25).
        EXPECT_EQ(clip.positions_mm(f, c), value.get<double>())
            << file << " frame " << f << " col " << c;
      }
    }
  }
  if (warning.empty()) {
    EXPECT_TRUE(loaded.warnings.empty()) << loaded.warnings.front();
  } else {
    EXPECT_TRUE(contains(loaded.warnings, warning)) << file;
    EXPECT_TRUE(contains(loaded.warnings, path.string())) << "the warning names the file";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, VendorC3d,
    ::testing::Values(VendorCase{"repeated_labels.c3d", "RKNE (3x: RKNE_2, RKNE_3)"},
                      VendorCase{"numeric_labels.c3d", "1 (2x: 1_2); 2 (2x: 2_2)"},
                      VendorCase{"nonfinite_points.c3d", ""},
                      VendorCase{"mips_int.c3d", "outside the parameter section"},
                      VendorCase{"mips_float.c3d", "outside the parameter section"},
                      VendorCase{
                          "dec_force_plates.c3d",
                          "ANALOG:USED × ANALOG:RATE / POINT:RATE gives 24 analog values a frame"}),
    [](const ::testing::TestParamInfo<VendorCase>& param_info) {
      return param_info.param.file.substr(0, param_info.param.file.find('.'));
    });

TEST(VendorC3dTest, TheMipsFilesLastOffsetIsByteSwappedAndPointsIntoTheData) {
  // What the fixture reproduces, from the bytes: the LABELS entry's offset word (big-endian, as
  // every word of a MIPS file) reads 0x1300, which leads past the parameter block.
  const auto bytes = file_bytes(test::fixtures_dir() / "c3d" / "mips_int.c3d");
  const std::string labels = "LABELS";
  const auto at =
      std::search(bytes.begin() + 512, bytes.begin() + 1024, labels.begin(), labels.end());
  ASSERT_NE(at, bytes.begin() + 1024);
  const auto offset_pos = static_cast<std::size_t>(at - bytes.begin()) + labels.size();
  EXPECT_EQ(bytes[offset_pos], 0x13);
  EXPECT_EQ(bytes[offset_pos + 1], 0x00);
  EXPECT_GT(offset_pos + 0x1300, 1024u);
  EXPECT_LT(offset_pos + 0x1300, bytes.size());
}

TEST(VendorC3dTest, AShortDecFileReadsItsWholeFramesWithAWarning) {
  // The force-plate file cut inside frame 101: frames of 4 points × 4 int16 words + 24 analog
  // words = 80 bytes from byte 1024.
  auto bytes = file_bytes(test::fixtures_dir() / "c3d" / "dec_force_plates.c3d");
  bytes.resize(1024 + 100 * 80 + 37);
  std::vector<std::string> warnings;
  const MotionClip clip = parse_c3d(bytes, "short.c3d", {}, warnings);
  ASSERT_EQ(clip.frames(), 100);
  const auto& rows = reference().at("dec_force_plates.c3d").at("positions_mm");
  for (Eigen::Index c = 0; c < clip.positions_mm.cols(); ++c)
    EXPECT_EQ(clip.positions_mm(99, c), rows[99][static_cast<std::size_t>(c)].get<double>());
  EXPECT_TRUE(contains(warnings,
                       "short.c3d (byte offset 9024): the file holds 100 whole frames, "
                       "but its frame count says 152"));
}

TEST(VendorC3dTest, ANonFiniteCoordinateIsAGapNotAnError) {
  std::vector<std::string> warnings;
  const MotionClip clip =
      read_c3d(test::fixtures_dir() / "c3d" / "nonfinite_points.c3d", {}, warnings);
  // Frame 1 (0-based 0): LTOES_CGM_2.4A stored as NaN, NaN, NaN with residual 0.
  EXPECT_TRUE(std::isnan(clip.positions_mm(0, 3)));
  // One infinite coordinate takes the whole sample: y = −∞ at frame 3 of point 1.
  EXPECT_TRUE(std::isnan(clip.positions_mm(3, 3)));
  EXPECT_TRUE(std::isnan(clip.positions_mm(3, 5)));
  EXPECT_FALSE(std::isnan(clip.positions_mm(1, 3)));
}

const char* kTrcRepeated =
    "PathFileType\t4\t(X/Y/Z)\tcortex.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumF"
    "rames\n"
    "100\t100\t2\t3\tmm\t100\t1\t2\n"
    "Frame#\tTime\tRKNE\t\t\tRKNE\t\t\tLKNE\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\n"
    "\n"
    "1\t0\t1\t2\t3\t4\t5\t6\t7\t8\t9\n"
    "2\t0.01\t11\t12\t13\t14\t15\t16\t17\t18\t19\n";

TEST(VendorTrcTest, RepeatedMarkerNamesReadByDefaultWithAWarning) {
  std::vector<std::string> warnings;
  const MotionClip clip = parse_trc(kTrcRepeated, "cortex.trc", {}, warnings);
  EXPECT_EQ(clip.point_names, (std::vector<std::string>{"RKNE", "RKNE_2", "LKNE"}));
  ASSERT_EQ(clip.frames(), 2);
  EXPECT_EQ(clip.positions_mm(1, 3), 14.0);  // the second RKNE's x: column 6 of row 2
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("cortex.trc:4"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("RKNE (2x: RKNE_2)"), std::string::npos) << warnings[0];
}

struct UniqueCase {
  std::vector<std::string> names;
  std::vector<std::string> unique;
  std::vector<std::string> report;
};
class UniqueNames : public ::testing::TestWithParam<UniqueCase> {};

TEST_P(UniqueNames, FirstKeepsItsNameRepeatsGetTheSmallestFreeSuffix) {
  std::vector<std::string> names = GetParam().names;
  EXPECT_EQ(make_point_names_unique(names), GetParam().report);
  EXPECT_EQ(names, GetParam().unique);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, UniqueNames,
    ::testing::Values(
        UniqueCase{{"A", "B"}, {"A", "B"}, {}},
        UniqueCase{{"A", "A", "A"}, {"A", "A_2", "A_3"}, {"A (3x: A_2, A_3)"}},
        // A real "A_2" later in the list keeps its name; the repeat skips it.
        UniqueCase{{"A", "A", "A_2"}, {"A", "A_3", "A_2"}, {"A (2x: A_3)"}},
        UniqueCase{{"B", "A", "B", "A"}, {"B", "A", "B_2", "A_2"}, {"B (2x: B_2)", "A (2x: A_2)"}},
        UniqueCase{{"A_2", "A", "A_2", "A"},
                   {"A_2", "A", "A_2_2", "A_3"},
                   {"A_2 (2x: A_2_2)", "A (2x: A_3)"}}));

// A fuzzed C3D file labelled 65 535 points alike; each repeat used to try every suffix from _2
// again. The names are still the smallest free suffixes, in order.
TEST(UniqueNamesAtScale, ManyRepeatsOfOneLabelAreNumberedInOrder) {
  std::vector<std::string> names(65535, "P");
  names[3] = "P_5";  // a real name on the way is skipped, as above
  const auto report = make_point_names_unique(names);
  ASSERT_EQ(report.size(), 1u);
  EXPECT_EQ(names[0], "P");
  EXPECT_EQ(names[1], "P_2");
  EXPECT_EQ(names[2], "P_3");
  EXPECT_EQ(names[3], "P_5");
  EXPECT_EQ(names[4], "P_4");
  EXPECT_EQ(names[5], "P_6");
  EXPECT_EQ(names.back(), "P_65535");
}

// 65 535 distinct names (what a C3D header count allows, labels "P1" … when none are given): no
// report, nothing renamed.
TEST(UniqueNamesAtScale, ManyDistinctNamesAreLeftAlone) {
  std::vector<std::string> names;
  // Appended, not "P" + std::to_string(i): GCC 12 warns falsely about that operator+ at -O3
  // (-Wrestrict, GCC bug 105329).
  for (int i = 1; i <= 65535; ++i) names.push_back(std::string("P").append(std::to_string(i)));
  const std::vector<std::string> before = names;
  EXPECT_TRUE(make_point_names_unique(names).empty());
  EXPECT_EQ(names, before);
}

TEST(ValidateTest, NamesEachRepeatedPointName) {
  MotionClip clip;
  clip.fps = 100.0;
  clip.point_names = {"B", "A", "B", "C", "A", "B"};
  clip.positions_mm = Eigen::MatrixXd::Zero(1, 18);
  try {
    validate(clip, "clip");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(),
                 "clip: invalid motion; point name 'B' repeated; point name 'A' repeated; point "
                 "name 'B' repeated");
  }
  clip.point_names = {"B", "A", "C", "A_2", "B_2", "B_3"};
  EXPECT_NO_THROW(validate(clip, "clip"));
}

}  // namespace
}  // namespace duet
