// TRC reader/writer: write → read round trip to the printed precision, gaps, units, a
// spreadsheet-mangled file read leniently; and the broken-file corpus of tests/data/bad/ for
// every reader of this module (ASF, AMC, C3D, TRC) — each must fail with a ParseError naming the
// file and a line or byte offset.
#include "duet/io/trc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "duet/io/asf_amc.hpp"
#include "duet/io/c3d.hpp"
#include "duet/io/error.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

TEST(TrcTest, RoundTripKeepsValuesToThePrintedPrecisionAndGaps) {
  MotionClip clip;
  clip.point_names = {"LFHD", "RFHD", "C7"};
  clip.fps = 120.0;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2000.0, 2000.0);
  clip.positions_mm.resize(50, 9);
  for (Eigen::Index i = 0; i < clip.positions_mm.size(); ++i) clip.positions_mm.data()[i] = u(rng);
  clip.positions_mm.block(10, 3, 5, 3).setConstant(std::nan(""));
  test::TempDir dir;
  write_trc(dir / "out.trc", clip);
  std::vector<std::string> warnings;
  const MotionClip back = read_trc(dir / "out.trc", {}, warnings);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(back.point_names, clip.point_names);
  EXPECT_EQ(back.fps, 120.0);
  ASSERT_EQ(back.frames(), 50);
  for (Eigen::Index i = 0; i < clip.positions_mm.size(); ++i) {
    const double a = clip.positions_mm.data()[i], b = back.positions_mm.data()[i];
    if (std::isnan(a)) {
      EXPECT_TRUE(std::isnan(b));
    } else {
      EXPECT_NEAR(a, b, 5e-7 + 1e-12);  // printed with 6 decimals: half a unit in the last place
    }
  }
}

const char* kTrcMetres =
    "PathFileType\t4\t(X/Y/Z)\tm.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumF"
    "rames\n"
    "60\t60\t2\t2\tm\t60\t1\t2\n"
    "Frame#\tTime\tA\t\t\tB\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
    "\n"
    "1\t0\t0.5\t1.25\t-2\t\t\t\n"
    "2\t0.0166667\t1\t2\t3\t4\t5\t6\n";

TEST(TrcTest, UnitsAndEmptyFieldsAsGaps) {
  std::vector<std::string> warnings;
  const MotionClip clip = parse_trc(kTrcMetres, "m.trc", {}, warnings);
  EXPECT_EQ(clip.fps, 60.0);
  EXPECT_EQ(clip.point(0, 0), Eigen::Vector3d(500, 1250, -2000));  // exact: binary fractions × 1000
  EXPECT_TRUE(clip.point(0, 1).array().isNaN().all());
  EXPECT_EQ(clip.point(1, 1), Eigen::Vector3d(4000, 5000, 6000));
}

// The same data as a spreadsheet saves it: commas, CRLF, quoted names, every row padded to the
// widest with trailing commas, and NumFrames left at a stale value.
const char* kSpreadsheet =
    "PathFileType,4,(X/Y/Z),m.trc,,,,\r\n"
    "DataRate,CameraRate,NumFrames,NumMarkers,Units,OrigDataRate,OrigDataStartFrame,"
    "OrigNumFrames\r\n"
    "60,60,5,2,m,60,1,2\r\n"
    "Frame#,Time,\"A\",,,\"B\",,\r\n"
    ",,X1,Y1,Z1,X2,Y2,Z2\r\n"
    ",,,,,,,\r\n"
    "1,0,0.5,1.25,-2,,,\r\n"
    "2,0.0166667,1,2,3,4,5,6\r\n";

TEST(TrcTest, SpreadsheetResaveIsReadLeniently) {
  std::vector<std::string> warnings;
  try {
    parse_trc(kSpreadsheet, "s.trc", {}, warnings);
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_TRUE(e.lenient_could_read());
    EXPECT_EQ(e.where().line, 1);
  }
  ReadOptions lenient;
  lenient.lenient = true;
  const MotionClip clip = parse_trc(kSpreadsheet, "s.trc", lenient, warnings);
  const MotionClip reference = parse_trc(kTrcMetres, "m.trc", {}, warnings);
  EXPECT_EQ(clip.point_names, reference.point_names);
  ASSERT_EQ(clip.frames(), 2);
  EXPECT_TRUE((clip.positions_mm.array().isNaN() == reference.positions_mm.array().isNaN()).all());
  EXPECT_EQ(clip.point(1, 1), reference.point(1, 1));
  EXPECT_GE(warnings.size(), 3u);  // commas, quotes, NumFrames
}

// ---- The broken-file corpus: tests/data/bad/{asf,amc,c3d,trc}/ ----

std::vector<std::filesystem::path> bad_files() {
  std::vector<std::filesystem::path> files;
  for (const char* format : {"asf", "amc", "c3d", "trc"}) {
    const auto dir = test::fixtures_dir() / "bad" / format;
    if (!std::filesystem::exists(dir)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      const auto ext = entry.path().extension().string();
      // An AMC folder also holds the subjects' (valid) .asf skeletons.
      if (std::string(".") + format == ext) files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

class BadCorpus : public ::testing::TestWithParam<std::filesystem::path> {};

TEST_P(BadCorpus, ReaderThrowsParseErrorNamingFileAndPlace) {
  const auto& path = GetParam();
  const std::string ext = path.extension().string();
  std::vector<std::string> warnings;
  try {
    if (ext == ".asf") {
      read_asf(path, {}, warnings, nullptr);
    } else if (ext == ".amc") {
      read_amc(path, {}, warnings);
    } else if (ext == ".c3d") {
      read_c3d(path, {}, warnings);
    } else {
      read_trc(path, {}, warnings);
    }
    FAIL() << path << " was read without error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), path.string());
    EXPECT_TRUE(e.where().line.has_value() || e.where().byte_offset.has_value()) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(Files, BadCorpus, ::testing::ValuesIn(bad_files()),
                         [](const ::testing::TestParamInfo<std::filesystem::path>& param_info) {
                           std::string name = param_info.param.parent_path().filename().string() +
                                              "_" + param_info.param.stem().string();
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

}  // namespace
}  // namespace duet
