// `duet calibrate` and `duet silhouettes` end to end: outputs, JSON, exit codes, messages.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "duet/vision/background.hpp"
#include "duet/vision/camera.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

std::string duet_command(const std::string& args) {
  return test::duet_binary().string() + " " + args;
}

// The last line of output that starts a JSON object, through the end.
nlohmann::json json_of(const std::string& output) {
  return nlohmann::json::parse(output.substr(output.find('{')));
}

TEST(CalibrateCli, SampleBoardsWriteACameraFile) {
  DUET_REQUIRE_DATA("calib/opencv_chessboards/left01.jpg");
  test::TempDir dir;
  const auto boards = test::data_dir() / "calib/opencv_chessboards";
  std::string images;
  for (const char* n :
       {"01", "02", "03", "04", "05", "06", "07", "08", "09", "11", "12", "13", "14"}) {
    images += fmt::format(" {}", (boards / fmt::format("left{}.jpg", n)).string());
  }
  std::string output;
  const int status = test::run_command(
      duet_command("calibrate --images" + images + " --board 9x6 --square 25 --out " +
                   (dir / "cam.json").string() + " --json 2>/dev/null"),
      &output);
  ASSERT_EQ(status, 0) << output;
  const auto json = json_of(output);
  EXPECT_LT(json.at("rms_reprojection_px").get<double>(), 0.5);
  const Camera cam = read_camera(dir / "cam.json");
  EXPECT_EQ(cam.width, 640);
  EXPECT_NEAR(cam.K(0, 0), json.at("fx").get<double>(), 1e-9);
}

TEST(CalibrateCli, BadBoardIsAUsageError) {
  test::TempDir dir;
  std::string output;
  const int status = test::run_command(
      duet_command("calibrate --images a.jpg b.jpg c.jpg --board 9by6 --square -1 --out " +
                   (dir / "cam.json").string() + " 2>&1"),
      &output);
  EXPECT_EQ(status, 2) << output;
  EXPECT_NE(output.find("--board"), std::string::npos) << output;
  EXPECT_NE(output.find("--square"), std::string::npos) << output;
  EXPECT_FALSE(std::filesystem::exists(dir / "cam.json"));
}

TEST(SilhouettesCli, SyntheticFramesGiveTheKnownMask) {
  test::TempDir dir;
  cv::RNG rng(9);
  const cv::Mat scene(60, 80, CV_8UC3, cv::Scalar(90, 140, 110));
  auto noisy = [&](const cv::Mat& clean) {
    cv::Mat noise(clean.size(), CV_16SC3), out;
    rng.fill(noise, cv::RNG::NORMAL, 0, 3);
    cv::Mat wide;
    clean.convertTo(wide, CV_16SC3);
    wide += noise;
    wide.convertTo(out, CV_8UC3);
    return out;
  };
  std::filesystem::create_directories(dir / "bg");
  std::filesystem::create_directories(dir / "video");
  for (int i = 0; i < 20; ++i)
    cv::imwrite((dir / fmt::format("bg/{:03d}.png", i)).string(), noisy(scene));
  for (int i = 0; i < 6; ++i) {
    cv::Mat frame = scene.clone();
    frame(cv::Rect(5 + 10 * i, 10, 12, 30)).setTo(cv::Scalar(200, 30, 200));
    cv::imwrite((dir / fmt::format("video/{:03d}.png", i)).string(), noisy(frame));
  }
  std::string output;
  const int status =
      test::run_command(duet_command("silhouettes --video " + (dir / "video").string() +
                                     " --background " + (dir / "bg").string() + " --out " +
                                     (dir / "masks").string() + " --json 2>/dev/null"),
                        &output);
  ASSERT_EQ(status, 0) << output;
  EXPECT_EQ(json_of(output).at("frames").get<long>(), 6);
  for (int i = 0; i < 6; ++i) {
    const cv::Mat mask =
        cv::imread((dir / fmt::format("masks/frame_{:06d}.png", i)).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(mask.empty()) << "frame " << i;
    cv::Mat truth = cv::Mat::zeros(mask.size(), CV_8UC1);
    truth(cv::Rect(5 + 10 * i, 10, 12, 30)).setTo(255);
    const MaskScore score = score_mask(mask, truth);
    // The clean-up rounds the rectangle's corners; everything else must match.
    EXPECT_GT(score.precision, 0.97) << "frame " << i;
    EXPECT_GT(score.recall, 0.97) << "frame " << i;
  }
}

TEST(SilhouettesCli, UnreadableVideoIsAnInputError) {
  test::TempDir dir;
  test::write_text(dir / "fake.avi", "not a video");
  std::string output;
  const int status =
      test::run_command(duet_command("silhouettes --video " + (dir / "fake.avi").string() +
                                     " --out " + (dir / "m").string() + " 2>&1"),
                        &output);
  EXPECT_EQ(status, 3) << output;
  EXPECT_NE(output.find("fake.avi"), std::string::npos) << output;
  EXPECT_FALSE(std::filesystem::exists(dir / "m"));
  EXPECT_EQ(
      test::run_command(duet_command("silhouettes --video x --method vibe --out y 2>/dev/null")),
      2);
}

TEST(SilhouettesCli, VtestMedianBackgroundToVideo) {
  DUET_REQUIRE_DATA("video/vtest.avi");
  test::TempDir dir;
  std::string output;
  const int status = test::run_command(
      duet_command("silhouettes --video " + (test::data_dir() / "video/vtest.avi").string() +
                   " --median-frames 15 --max-frames 5 --out " + (dir / "masks.avi").string() +
                   " --json 2>/dev/null"),
      &output);
  ASSERT_EQ(status, 0) << output;
  const auto json = json_of(output);
  EXPECT_EQ(json.at("frames").get<long>(), 5);
  // Pedestrians cover a few percent of the street scene, never most of it.
  EXPECT_GT(json.at("mean_foreground_fraction").get<double>(), 0.001);
  EXPECT_LT(json.at("mean_foreground_fraction").get<double>(), 0.2);
  EXPECT_TRUE(std::filesystem::exists(dir / "masks.avi"));
}

}  // namespace
}  // namespace duet
