// `duet synth` end to end: a short CMU slice placed in front of a camera writes one
// silhouette and one shaded PNG per frame, the truth as pose CSV, atomically.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "test_support.hpp"

namespace duet::test {
namespace {

namespace fs = std::filesystem;

// A camera 4 m in front of the origin looking back at it (see tests/render/cmu_body_test.cpp).
const char* kCamera = R"({"width": 160, "height": 120,
  "K": [200, 0, 80, 0, 200, 60, 0, 0, 1], "dist": [0, 0, 0, 0, 0],
  "R": [1, 0, 0, 0, -1, 0, 0, 0, -1], "t": [0, 900, 4000]})";

TEST(SynthCli, WritesFramesSilhouettesAndTruth) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir dir;
  write_text(dir / "cam.json", kCamera);
  const fs::path out = dir / "synth";
  std::string output;
  // 120 fps source, frames 1–60 resampled to 30 fps → 15 frames; --frames 6 keeps 6.
  ASSERT_EQ(
      run_command(duet_command({"synth --motion", quoted(data_dir() / "cmu/18_01.bvh"),
                                "--unit cmu --drop-first 1 --camera", quoted(dir / "cam.json"),
                                "--place 0,0,0 --frames 6 --noise 0.01 --seed 3 --json", "--out",
                                quoted(out), "2>/dev/null"}),
                  &output),
      0)
      << output;
  // run_command merges standard error (the progress lines) in front of the JSON.
  const auto report = nlohmann::json::parse(output.substr(output.find('{')));
  EXPECT_EQ(report["frames"], 6);
  EXPECT_EQ(report["frames_out_of_view"], 0);
  int silhouettes = 0;
  for (const auto& entry : fs::directory_iterator(out / "silhouettes")) {
    (void)entry;
    ++silhouettes;
  }
  EXPECT_EQ(silhouettes, 6);
  EXPECT_TRUE(fs::exists(out / "frames" / "000005.png"));
  EXPECT_TRUE(fs::exists(out / "camera.json"));
  const cv::Mat first =
      cv::imread((out / "silhouettes" / "000000.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(first.cols, 160);
  // A person ~1.7 m tall at 4 m with f = 200 px covers roughly 85 × 25 px; 1 % noise adds ~190.
  EXPECT_GT(cv::countNonZero(first), 800);
  EXPECT_LT(cv::countNonZero(first), 5000);
  // truth.csv: header + 6 rows, 2 + 3·20 columns.
  const std::string truth = read_text(out / "truth.csv");
  EXPECT_EQ(std::count(truth.begin(), truth.end(), '\n'), 7);
  EXPECT_THAT(truth, ::testing::StartsWith("frame,time_s,head_top_x,"));
  // No temporary folder left beside the output.
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    (void)entry;
    ++entries;
  }
  EXPECT_EQ(entries, 2);  // cam.json, synth
}

TEST(SynthCli, BadOptionsAreListedAndNothingIsWritten) {
  TempDir dir;
  write_text(dir / "cam.json", kCamera);
  std::string output;
  EXPECT_EQ(
      run_command(duet_command({"synth --motion nowhere.bvh --camera", quoted(dir / "cam.json"),
                                "--noise 2 --fps -1 --out", quoted(dir / "o"), "2>&1"}),
                  &output),
      2);
  EXPECT_THAT(output, ::testing::HasSubstr("--noise"));
  EXPECT_THAT(output, ::testing::HasSubstr("--fps"));
  EXPECT_FALSE(fs::exists(dir / "o"));
}

}  // namespace
}  // namespace duet::test
