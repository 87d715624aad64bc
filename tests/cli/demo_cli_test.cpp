// `duet demo --quick` end to end: the whole chain runs on the real data in DUET_DATA
// and leaves every file it promises — models, footage, composite, B as CSV and BVH, viewer,
// report, summary — with numbers that are finite and a composite that differs from the footage
// exactly where a character was drawn.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "test_support.hpp"

namespace duet::test {
namespace {

namespace fs = std::filesystem;

int frame_count(const fs::path& video, cv::Size* size) {
  cv::VideoCapture capture(video.string());
  int frames = 0;
  cv::Mat frame;
  while (capture.read(frame)) {
    *size = frame.size();
    ++frames;
  }
  return frames;
}

TEST(DemoCli, QuickRunWritesEverythingItPromises) {
  DUET_REQUIRE_DATA("cmu/18_06.bvh");
  DUET_REQUIRE_DATA("cmu/19_04.bvh");
  DUET_REQUIRE_DATA("video/vtest.avi");
  TempDir dir;
  const fs::path out = dir / "demo";
  std::string output;
  ASSERT_EQ(run_command(duet_command("demo --quick --json --out " + quoted(out)), &output), 0)
      << output;
  const auto summary = nlohmann::json::parse(read_text(out / "summary.json"));
  const auto& headline = summary.at("headline");
  const int frames = headline.at("frames").get<int>();
  EXPECT_EQ(frames, 24);  // --quick runs 24 held-out frames
  EXPECT_EQ(headline.at("scene"), "pull");
  EXPECT_EQ(summary.at("configuration").at("held-out pair"), "18_06 / 19_06");
  EXPECT_EQ(summary.at("configuration").at("training pair"), "18_04 / 19_04");
  for (const char* key :
       {"tracking error mean (mm)", "response error, live windowed (mm)",
        "response error, standard (mm)", "response error, windowed (mm)",
        "baseline: mean pose (mm)", "baseline: nearest neighbour (mm)", "live loop frames/s",
        "contact distance, true B (mm)", "contact distance, live B (mm)"}) {
    const double v = headline.at(key).get<double>();
    EXPECT_TRUE(std::isfinite(v) && v > 0.0) << key << " = " << v;
  }
  for (const char* stage : {"silhouette", "track", "respond", "composite", "total"}) {
    EXPECT_GT(summary.at("live loop per stage (ms, budget 33 ms a frame)")
                  .at(stage)
                  .at("mean_ms")
                  .get<double>(),
              0.0)
        << stage;
  }
  for (const auto& [key, path] : summary.at("files").items())
    EXPECT_TRUE(fs::exists(path.get<std::string>())) << key;

  cv::Size footage_size, composite_size;
  EXPECT_EQ(frame_count(out / "footage.mp4", &footage_size), frames);
  EXPECT_EQ(frame_count(summary.at("files").at("composite").get<std::string>(), &composite_size),
            frames);
  EXPECT_EQ(composite_size, footage_size);

  // B was drawn: the composite differs from the footage in a body-sized number of pixels of
  // every frame, and in far fewer than all of them.
  cv::VideoCapture footage((out / "footage.mp4").string());
  cv::VideoCapture composite(summary.at("files").at("composite").get<std::string>());
  cv::Mat a, b, diff, grey;
  for (int f = 0; f < frames && footage.read(a) && composite.read(b); ++f) {
    cv::absdiff(a, b, diff);
    cv::extractChannel(diff, grey, 1);
    const int changed = cv::countNonZero(grey > 40);
    EXPECT_GT(changed, 200) << "frame " << f;
    EXPECT_LT(changed, a.total() / 3) << "frame " << f;
  }

  // The pages are self-contained and hold their data.
  const std::string report = read_text(out / "report.html");
  EXPECT_THAT(report, ::testing::HasSubstr("DUET_DATA"));
  EXPECT_THAT(report, ::testing::Not(::testing::HasSubstr("src=\"http")));
  EXPECT_THAT(report, ::testing::HasSubstr("Contact: A's"));
  const std::string viewer = read_text(out / "viewer.html");
  EXPECT_THAT(viewer, ::testing::HasSubstr("DUET_DATA"));
  EXPECT_THAT(viewer, ::testing::HasSubstr("B (true)"));
  // The split says where B's error lies: placement and pose are parts of one error, so neither
  // exceeds the whole by more than the other.
  const auto& split =
      summary.at("error split of B (live windowed, and the baselines)").at("live windowed");
  const double whole = headline.at("response error, live windowed (mm)").get<double>();
  EXPECT_GT(split.at("placement (mm)").get<double>(), 0.0);
  EXPECT_LE(split.at("pose (mm)").get<double>(), whole + split.at("placement (mm)").get<double>());
}

TEST(DemoCli, SquatsSceneHoldsOutTheSecondHalf) {
  DUET_REQUIRE_DATA("cmu/22_14.bvh");
  DUET_REQUIRE_DATA("video/vtest.avi");
  TempDir dir;
  const fs::path out = dir / "demo";
  std::string output;
  ASSERT_EQ(
      run_command(duet_command("demo --scene squats --quick --json --out " + quoted(out)), &output),
      0)
      << output;
  const auto summary = nlohmann::json::parse(read_text(out / "summary.json"));
  EXPECT_EQ(summary.at("headline").at("scene"), "squats");
  EXPECT_EQ(summary.at("configuration").at("training pair"), "22_14 / 23_14 [:half]");
  EXPECT_EQ(summary.at("headline").at("frames").get<int>(), 24);
}

TEST(DemoCli, StreetSceneTracksARealPedestrianAndWritesTheCompanion) {
  DUET_REQUIRE_DATA("cmu/20_04.bvh");
  DUET_REQUIRE_DATA("pets2009-gt/gt-dev.txt");
  DUET_REQUIRE_DATA("video/vtest.avi");
  TempDir dir;
  const fs::path out = dir / "demo";
  std::string output;
  ASSERT_EQ(
      run_command(duet_command("demo --scene street --quick --json --out " + quoted(out)), &output),
      0)
      << output;
  const auto summary = nlohmann::json::parse(read_text(out / "summary.json"));
  const auto& headline = summary.at("headline");
  EXPECT_EQ(headline.at("scene"), "street");
  EXPECT_EQ(headline.at("person").get<int>(), 2);
  EXPECT_EQ(headline.at("first frame").get<int>(), 467);  // person 2's first box in gt-dev.txt
  EXPECT_EQ(headline.at("frames").get<int>(), 10);
  // The start is found from the person's own box: the pelvis lands within a few metres of the
  // annotation (a track on the wrong person would be tens of metres off on this square).
  const double ground = headline.at("ground error mean (m)").get<double>();
  EXPECT_TRUE(std::isfinite(ground) && ground < 3.0) << ground;
  EXPECT_DOUBLE_EQ(summary.at("configuration").at("footage fps").get<double>(), 7.0);
  for (const auto& [key, path] : summary.at("files").items())
    EXPECT_TRUE(fs::exists(path.get<std::string>())) << key;
  cv::Size size;
  EXPECT_EQ(frame_count(summary.at("files").at("composite").get<std::string>(), &size), 10);
  EXPECT_EQ(size, cv::Size(768, 576));
}

TEST(DemoCli, AnUnknownSceneIsAFlagError) {
  TempDir dir;
  std::string output;
  EXPECT_EQ(run_command(duet_command("demo --scene tango --out " + quoted(dir / "demo")), &output),
            2);
  EXPECT_THAT(output, ::testing::HasSubstr("--scene"));
  EXPECT_FALSE(fs::exists(dir / "demo"));
}

}  // namespace
}  // namespace duet::test
