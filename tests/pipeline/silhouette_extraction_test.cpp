// extract_silhouettes on a folder of frames whose silhouettes are known: a textured scene with a
// magenta square that moves across it.
#include "duet/pipeline/silhouette_extraction.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "duet/io/error.hpp"

namespace duet {
namespace {

constexpr int kFrames = 12;
const cv::Size kSize(96, 64);

cv::Rect square_at(int t) { return {4 + 6 * t, 20, 16, 16}; }

class SilhouetteExtractionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("duet_silhouette_extraction_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    cv::RNG rng(5);
    cv::Mat scene(kSize, CV_8UC3);
    for (int y = 0; y < kSize.height; y += 8)
      for (int x = 0; x < kSize.width; x += 8)
        scene(cv::Rect(x, y, 8, 8))
            .setTo(cv::Scalar(60 + 20 * ((x / 8) % 5), 140, 90 + 10 * (y / 8)));
    for (int t = 0; t < kFrames; ++t) {
      cv::Mat frame = scene.clone();
      cv::Mat noise(kSize, CV_16SC3);
      rng.fill(noise, cv::RNG::NORMAL, 0.0, 2.0);
      frame.convertTo(frame, CV_16SC3);
      frame += noise;
      frame.convertTo(frame, CV_8UC3);
      frame(square_at(t)).setTo(cv::Scalar(200, 30, 200));
      ASSERT_TRUE(cv::imwrite((dir_ / cv::format("f%02d.png", t)).string(), frame));
    }
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(SilhouetteExtractionTest, EveryFrameInOrderWithItsSquare) {
  SilhouetteExtractionOptions options;
  options.footage = dir_;
  options.background_model.median_frames = kFrames;
  options.background_model.cleanup = MaskCleanup{0, 0};
  std::vector<long> done;
  std::vector<double> recall;
  const SilhouetteExtraction out =
      extract_silhouettes(options, [&](const cv::Mat& mask, const SilhouetteProgress& p) {
        ASSERT_EQ(mask.size(), kSize);
        done.push_back(p.frames_done);
        EXPECT_EQ(p.frames_expected, kFrames);
        const cv::Rect square = square_at(static_cast<int>(p.frames_done - 1));
        recall.push_back(cv::countNonZero(mask(square)) / static_cast<double>(square.area()));
      });
  EXPECT_EQ(out.frames, kFrames);
  EXPECT_EQ(out.method, "horprasert");
  EXPECT_DOUBLE_EQ(out.footage_fps, 30.0);
  ASSERT_EQ(done.size(), static_cast<std::size_t>(kFrames));
  for (int t = 0; t < kFrames; ++t) {
    EXPECT_EQ(done[t], t + 1);
    EXPECT_GT(recall[t], 0.95) << "frame " << t;
  }
  // The square is 256 of 6144 pixels; the noise adds little at the default detection rate.
  EXPECT_NEAR(out.mean_foreground_fraction, 256.0 / 6144.0, 0.01);
}

TEST_F(SilhouetteExtractionTest, MaxFramesStopsAndBadOptionsAreRefusedFirst) {
  SilhouetteExtractionOptions options;
  options.footage = dir_;
  options.max_frames = 4;
  long calls = 0;
  const SilhouetteExtraction out =
      extract_silhouettes(options, [&](const cv::Mat&, const SilhouetteProgress& p) {
        ++calls;
        EXPECT_EQ(p.frames_expected, 4);
      });
  EXPECT_EQ(out.frames, 4);
  EXPECT_EQ(calls, 4);
  options.max_frames = -1;
  options.background_model.median_frames = 1;
  options.footage = dir_ / "missing";
  EXPECT_THAT(options.problems(),
              ::testing::ElementsAre("background_model: median_frames must be ≥ 3, got 1",
                                     "max_frames must be ≥ 0, got -1"));
  try {
    (void)extract_silhouettes(options, {});
    FAIL() << "bad options accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), ::testing::StartsWith("silhouettes: background_model: median_frames"));
  }
}

}  // namespace
}  // namespace duet
