// End-to-end checks of the foundation commands through the built `duet` binary:
// help, info, convert, data fetch, and bad input leaving no output behind.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace duet::test {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

TEST(FoundationCli, HelpListsEverySubcommand) {
  std::string output;
  ASSERT_EQ(run_command(duet_command("--help"), &output), 0) << output;
  for (const char* name : {"info", "convert", "data", "demo"}) {
    EXPECT_THAT(output, HasSubstr(name));
  }
  for (const char* name : {"info", "convert", "data fetch", "demo"}) {
    std::string sub;
    EXPECT_EQ(run_command(duet_command(std::string(name) + " --help"), &sub), 0) << name;
    EXPECT_THAT(sub, HasSubstr("Usage")) << name;
  }
}

TEST(FoundationCli, InfoJsonOnCmuBvh) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  std::string output;
  ASSERT_EQ(run_command(duet_command("info --json --unit cmu '" +
                                     (data_dir() / "cmu/18_01.bvh").string() + "'"),
                        &output),
            0)
      << output;
  const auto j = nlohmann::json::parse(output);
  EXPECT_EQ(j["format"], "bvh");
  EXPECT_EQ(j["frames"], 304);
  EXPECT_NEAR(j["fps"].get<double>(), 120.0, 0.01);  // Frame Time .0083333 → 120.0005 fps
  EXPECT_EQ(j["skeleton"]["joints"], 31);
  EXPECT_EQ(j["skeleton"]["channels"], 96);
  EXPECT_NEAR(j["skeleton"]["mm_per_unit"].get<double>(), 56.444, 1e-9);
  // A standing adult: the bounding box is between 1.4 m and 2.2 m tall.
  const double height =
      j["bounding_box_mm"]["max"][1].get<double>() - j["bounding_box_mm"]["min"][1].get<double>();
  EXPECT_GT(height, 1400.0);
  EXPECT_LT(height, 2200.0);
}

TEST(FoundationCli, ConvertBvhToCsvAndCsvRoundTripIsExact) {
  DUET_REQUIRE_DATA("cmu/19_01.bvh");
  TempDir dir;
  const auto csv = dir / "b.csv";
  const auto csv2 = dir / "b2.csv";
  std::string output;
  ASSERT_EQ(
      run_command(duet_command("convert --unit cmu '" + (data_dir() / "cmu/19_01.bvh").string() +
                               "' '" + csv.string() + "'"),
                  &output),
      0)
      << output;
  ASSERT_EQ(
      run_command(duet_command("convert '" + csv.string() + "' '" + csv2.string() + "'"), &output),
      0)
      << output;
  EXPECT_EQ(read_text(csv), read_text(csv2));
  EXPECT_THAT(read_text(csv).substr(0, 40), HasSubstr("frame,time_s,Hips_x,Hips_y,Hips_z"));
}

TEST(FoundationCli, ConvertDropFirstAndResample) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir dir;
  const auto csv = dir / "a30.csv";
  std::string output;
  ASSERT_EQ(run_command(
                duet_command("convert --unit cmu --drop-first 1 --fps 30 '" +
                             (data_dir() / "cmu/18_01.bvh").string() + "' '" + csv.string() + "'"),
                &output),
            0)
      << output;
  ASSERT_EQ(run_command(duet_command("info --json '" + csv.string() + "'"), &output), 0);
  const auto j = nlohmann::json::parse(output);
  EXPECT_NEAR(j["fps"].get<double>(), 30.0, 1e-6);
  // 303 capture frames at 120 fps span 302/120 s; at 30 fps that is floor(302/4) + 1 = 76 frames.
  EXPECT_EQ(j["frames"], 76);
}

TEST(FoundationCli, BadInputFailsClearlyAndLeavesNoOutput) {
  TempDir dir;
  const auto bad = dir / "broken.bvh";
  write_text(bad, "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 4 Xposition\n");
  const auto out = dir / "out.csv";
  std::string output;
  const int status =
      run_command(duet_command("convert '" + bad.string() + "' '" + out.string() + "'"), &output);
  EXPECT_EQ(status, 3) << output;
  EXPECT_THAT(output, HasSubstr("broken.bvh"));
  EXPECT_FALSE(fs::exists(out));
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().filename(), "broken.bvh") << "left behind: " << entry.path();
  }
}

TEST(FoundationCli, DataFetchFromLocalFolderVerifiesChecksums) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir dir;
  const auto source = dir / "source";
  fs::create_directories(source);
  fs::copy_file(data_dir() / "cmu/18_01.bvh", source / "18_01.bvh");
  std::string output;
  ASSERT_EQ(run_command(duet_command("data fetch --json --from '" + source.string() + "' --out '" +
                                     (dir / "data").string() + "' 18_01"),
                        &output),
            0)
      << output;
  const auto j = nlohmann::json::parse(output);
  EXPECT_EQ(j["files"][0]["verified_by"], "duet");
  EXPECT_TRUE(fs::exists(dir / "data/cmu/18_01.bvh"));
  EXPECT_THAT(read_text(dir / "data/cmu/SHA256SUMS"), HasSubstr("18_01.bvh"));

  // A corrupted copy is refused and not installed.
  write_text(source / "19_01.bvh", read_text(source / "18_01.bvh") + "\n");
  EXPECT_NE(run_command(duet_command("data fetch --from '" + source.string() + "' --out '" +
                                     (dir / "data").string() + "' 19_01"),
                        &output),
            0);
  EXPECT_THAT(output, HasSubstr("SHA-256"));
  EXPECT_FALSE(fs::exists(dir / "data/cmu/19_01.bvh"));
}

// Without a network: a host that cannot be reached is named as such, and the command leaves
// no folder behind (neither DIR nor DIR/cmu existed before).
TEST(FoundationCli, DataFetchSaysWhenTheHostCannotBeReachedAndLeavesNoFolder) {
  TempDir dir;
  for (const std::string source : {"http://127.0.0.1:9", "http://duet-no-such-host.invalid"}) {
    SCOPED_TRACE(source);
    std::string output;
    EXPECT_NE(run_command(duet_command("data fetch --from " + source + " --out '" +
                                       (dir / "data").string() + "' 18_01 2>&1"),
                          &output),
              0);
    const std::string host = source.substr(7);
    EXPECT_THAT(output, HasSubstr("cannot reach " + host)) << output;
    EXPECT_FALSE(fs::exists(dir / "data")) << output;
  }
  // An existing DIR stays, without an empty cmu/ in it.
  fs::create_directories(dir / "kept");
  std::string output;
  EXPECT_NE(run_command(duet_command("data fetch --from http://127.0.0.1:9 --out '" +
                                     (dir / "kept").string() + "' bandai 2>&1"),
                        &output),
            0);
  EXPECT_THAT(output, HasSubstr("cannot reach 127.0.0.1:9")) << output;
  EXPECT_TRUE(fs::is_directory(dir / "kept"));
  EXPECT_TRUE(fs::is_empty(dir / "kept"));
}

// A folder laid out like DUET_DATA as the source: a set takes what the folder has (warning
// about the rest); a CRLF copy of a file shipped with LF ends is installed as shipped; a trial
// duet has no checksum for is checked against the source's SHA256SUMS.
TEST(FoundationCli, DataFetchFromALocalLayout) {
  DUET_REQUIRE_DATA("cmu/22_14.bvh");
  DUET_REQUIRE_DATA("bandai/dataset-2/cfg/style_label.txt");
  TempDir dir;
  const auto source = dir / "source";
  fs::create_directories(source / "cmu");
  fs::create_directories(source / "bandai/dataset-2/cfg");
  std::string crlf;
  for (char c : read_text(data_dir() / "cmu/22_14.bvh")) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  write_text(source / "cmu/22_14.bvh", crlf);
  fs::copy_file(data_dir() / "bandai/dataset-2/cfg/style_label.txt",
                source / "bandai/dataset-2/cfg/style_label.txt");

  std::string output;
  const auto out = dir / "data";
  // Standard output only: each missing file is a warning on standard error.
  ASSERT_EQ(run_command("(" +
                            duet_command("data fetch --json --from '" + source.string() +
                                         "' --out '" + out.string() + "' all") +
                            " 2>/dev/null)",
                        &output),
            0)
      << output;
  const auto j = nlohmann::json::parse(output);
  ASSERT_EQ(j["files"].size(), 2u) << output;
  // 106 CMU trials of subjects 18-23 and 706 Bandai files (LICENSE and README at the top, a
  // README and 2 label files in each data set, 349 takes with their JSON) less the two present.
  EXPECT_EQ(j["missing"].size(), 106u + 706u - 2u);
  EXPECT_EQ(read_text(out / "cmu/22_14.bvh"), read_text(data_dir() / "cmu/22_14.bvh"));
  EXPECT_EQ(j["files"][0]["verified_by"], "duet (line ends made LF)") << output;
  EXPECT_EQ(j["files"][1]["verified_by"], "duet") << output;
  EXPECT_THAT(read_text(out / "bandai/SHA256SUMS"), HasSubstr("  dataset-2/cfg/style_label.txt"));
  EXPECT_FALSE(fs::exists(out / "bandai/dataset-1")) << "an empty folder was left";

  // A trial duet has no checksum for: the source's SHA256SUMS decides.
  write_text(source / "cmu/18_02.bvh", "not really a trial\n");
  write_text(source / "SHA256SUMS", std::string(64, '0') + "  ./cmu/18_02.bvh\n");
  EXPECT_NE(run_command(duet_command("data fetch --from '" + source.string() + "' --out '" +
                                     out.string() + "' 18_02 2>&1"),
                        &output),
            0);
  EXPECT_THAT(output, HasSubstr("the source's SHA256SUMS says")) << output;
  EXPECT_FALSE(fs::exists(out / "cmu/18_02.bvh"));
}

TEST(FoundationCli, DataFetchRejectsBadTrialNames) {
  std::string output;
  EXPECT_EQ(run_command(duet_command("data fetch --from /nonexistent nonsense"), &output), 2);
  EXPECT_THAT(output, HasSubstr("nonsense"));
}

}  // namespace
}  // namespace duet::test
