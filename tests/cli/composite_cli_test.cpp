// `duet composite` end to end: on a tiny synthetic video made here, a character B at
// 60 fps (resampled to the video's 30), a person A nearer the camera with silhouettes, the output
// video opens with the right frame count and size, the PNG frames show the character where its
// body projects and the real pixels where the person stands in front; broken inputs (a missing
// video, silhouettes of the wrong size, a NaN camera) fail and leave no output behind.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "duet/body/body_model.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/render/body_cones.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/vision/camera.hpp"
#include "duet/vision/camera_rig.hpp"
#include "test_support.hpp"

namespace duet::test {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 160;
constexpr int kHeight = 120;
constexpr int kVideoFrames = 8;
const cv::Scalar kBackground(90, 160, 90);  // BGR; flat, so MJPG keeps it nearly exact

// `duet composite <args>` in a subshell. run_command merges standard error; with `json_only` the
// subshell drops it, keeping the progress lines out of the JSON.
std::string composite_command(const std::string& args, bool json_only = false) {
  std::string command(1, '(');
  command += duet_command("composite " + args);
  command += json_only ? " 2>/dev/null)" : ")";
  return command;
}

Camera test_camera() {
  return look_at_camera(kWidth, kHeight, 250.0, {0, 1000, 5000}, {0, 900, 0});
}

// A standing adult 1.75 m tall facing +Z, arms slightly out (mm, Y up), at (x, 0, z).
BodyVertexMatrix standing_body(double x, double z) {
  BodyVertexMatrix v;
  const auto set = [&](BodyVertex which, double px, double py, double pz) {
    v.col(static_cast<int>(which)) << x + px, py, z + pz;
  };
  set(BodyVertex::HeadTop, 0, 1750, 0);
  set(BodyVertex::Neck, 0, 1500, 0);
  set(BodyVertex::Chest, 0, 1300, 20);
  set(BodyVertex::Pelvis, 0, 1000, 0);
  for (const double side : {1.0, -1.0}) {
    const bool left = side > 0;
    set(left ? BodyVertex::LeftShoulder : BodyVertex::RightShoulder, side * 190, 1450, 0);
    set(left ? BodyVertex::LeftElbow : BodyVertex::RightElbow, side * 260, 1170, 0);
    set(left ? BodyVertex::LeftWrist : BodyVertex::RightWrist, side * 300, 920, 60);
    set(left ? BodyVertex::LeftHand : BodyVertex::RightHand, side * 310, 830, 80);
    set(left ? BodyVertex::LeftHip : BodyVertex::RightHip, side * 100, 950, 0);
    set(left ? BodyVertex::LeftKnee : BodyVertex::RightKnee, side * 110, 520, 20);
    set(left ? BodyVertex::LeftAnkle : BodyVertex::RightAnkle, side * 110, 80, -20);
    set(left ? BodyVertex::LeftToe : BodyVertex::RightToe, side * 120, 20, 150);
  }
  return v;
}

// `frames` frames of one standing body at `fps`, as a pose CSV of the 20 vertices.
void write_body(const fs::path& path, const BodyVertexMatrix& body, int frames, double fps) {
  MotionClip clip;
  for (const auto& name : body_vertex_names()) clip.point_names.emplace_back(name);
  clip.fps = fps;
  clip.positions_mm.resize(frames, 3 * kBodyVertexCount);
  for (int f = 0; f < frames; ++f)
    clip.positions_mm.row(f) =
        Eigen::Map<const Eigen::RowVectorXd>(body.data(), 3 * kBodyVertexCount);
  write_pose_csv(path, clip);
}

int entries_in(const fs::path& folder) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    (void)entry;
    ++n;
  }
  return n;
}

// The character B stands at the origin; the person A 1.5 m nearer the camera and 150 mm to the
// right, covering part of B. Both are 1750 mm tall (the default body size).
const BodyVertexMatrix kCharacterBody = standing_body(0, 0);
const BodyVertexMatrix kPersonBody = standing_body(150, 1500);

class CompositeCli : public testing::Test {
 protected:
  void SetUp() override {
    camera_ = test_camera();
    write_camera(dir_ / "cam.json", camera_);
    cv::VideoWriter writer(video_.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0,
                           cv::Size(kWidth, kHeight), true);
    ASSERT_TRUE(writer.isOpened());
    const cv::Mat frame(kHeight, kWidth, CV_8UC3, kBackground);
    for (int f = 0; f < kVideoFrames; ++f) writer.write(frame);
    writer.release();
    // B: 12 frames at 60 fps → 6 at 30 (times 0 … 5/30 s within its 11/60 s): fewer than the
    // video's 8, so the command stops after 6 and says so.
    write_body(dir_ / "b.csv", kCharacterBody, 12, 60.0);
    write_body(dir_ / "a.csv", kPersonBody, kVideoFrames, 30.0);
    // The person's silhouettes: the rendered body, as `duet silhouettes` names its frames.
    const cv::Mat mask =
        BodyRenderer(camera_).cast(body_cones(kPersonBody, default_body_size())).mask;
    fs::create_directories(dir_ / "sil");
    for (int f = 0; f < kVideoFrames; ++f)
      ASSERT_TRUE(cv::imwrite((dir_ / "sil" / cv::format("frame_%06d.png", f)).string(), mask));
  }

  std::string base_args(const fs::path& out) const {
    return "--video " + quoted(video_) + " --camera " + quoted(dir_ / "cam.json") +
           " --character " + quoted(dir_ / "b.csv") + " --person " + quoted(dir_ / "a.csv") +
           " --out " + quoted(out);
  }

  TempDir dir_;
  fs::path video_ = dir_ / "footage.avi";
  Camera camera_;
};

TEST_F(CompositeCli, WritesTheVideoAndFramesWithCharacterAndOcclusion) {
  const fs::path out = dir_ / "out" / "composite.mp4";
  fs::create_directories(out.parent_path());
  std::string log;
  ASSERT_EQ(
      run_command(composite_command(base_args(out) + " --silhouettes " + quoted(dir_ / "sil") +
                                    " --frames-dir " + quoted(dir_ / "frames")),
                  &log),
      0)
      << log;
  EXPECT_NE(log.find("fewer than the video; stopped after 6"), std::string::npos) << log;
  EXPECT_NE(log.find("resampled to the video's 30 fps"), std::string::npos) << log;

  std::string output;
  ASSERT_EQ(run_command(composite_command(base_args(out) + " --silhouettes " +
                                              quoted(dir_ / "sil") + " --force --json",
                                          true),
                        &output),
            0)
      << output;
  const auto report = nlohmann::json::parse(output);
  for (const char* key : {"frames", "fps", "width", "height", "out", "codec", "codec_name",
                          "limited_by", "composite_ms_per_frame", "mean_occluded_fraction"})
    EXPECT_TRUE(report.contains(key)) << key;
  EXPECT_EQ(report["frames"], 6);
  EXPECT_EQ(report["width"], kWidth);
  EXPECT_EQ(report["height"], kHeight);
  const std::string codec = report["codec"];
  EXPECT_TRUE(codec == "avc1" || codec == "mp4v" || codec == "MJPG") << codec;
  EXPECT_GT(report["mean_occluded_fraction"].get<double>(), 0.0);

  // The video the report names opens with 6 frames of the camera's size.
  const fs::path written = report["out"].get<std::string>();
  EXPECT_EQ(written, codec == "MJPG" ? fs::path(out).replace_extension(".avi") : out);
  cv::VideoCapture capture(written.string());
  ASSERT_TRUE(capture.isOpened());
  int frames = 0;
  cv::Mat frame;
  while (capture.read(frame)) {
    EXPECT_EQ(frame.cols, kWidth);
    EXPECT_EQ(frame.rows, kHeight);
    ++frames;
  }
  EXPECT_EQ(frames, 6);
  // Nothing but the video in its folder: no temporary left.
  EXPECT_EQ(entries_in(out.parent_path()), 1);

  // The PNG frames (lossless): 6 of them.
  ASSERT_TRUE(fs::is_directory(dir_ / "frames"));
  EXPECT_EQ(entries_in(dir_ / "frames"), 6);
  const cv::Mat png = cv::imread((dir_ / "frames" / "frame_000005.png").string());
  ASSERT_EQ(png.size(), cv::Size(kWidth, kHeight));
  const auto near_background = [&](const cv::Vec3b& v) {
    // The input went through MJPG: a flat frame comes back within a few levels.
    for (int ch = 0; ch < 3; ++ch)
      if (std::abs(v[ch] - kBackground[ch]) > 6) return false;
    return true;
  };
  // Where B's and A's bodies overlap A is nearer (1.5 m, by construction): the real pixels;
  // where B is drawn clear of A: the character's colour, never the flat green. Masks are kept
  // 1 px inside their edges, where pixel-centre quantisation decides.
  const BodyRenderer renderer(camera_);
  const cv::Mat character = renderer.cast(body_cones(kCharacterBody, default_body_size())).mask;
  const cv::Mat person = renderer.cast(body_cones(kPersonBody, default_body_size())).mask;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  cv::Mat overlap, clear, person_grown, character_inner;
  cv::bitwise_and(character, person, overlap);
  cv::erode(overlap, overlap, kernel);
  cv::erode(character, character_inner, kernel);
  cv::dilate(person, person_grown, kernel);
  cv::bitwise_not(person_grown, person_grown);
  cv::bitwise_and(character_inner, person_grown, clear);
  ASSERT_GT(cv::countNonZero(overlap), 20);
  ASSERT_GT(cv::countNonZero(clear), 20);
  long real_in_overlap = 0, real_in_clear = 0;
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u) {
      const bool real = near_background(png.at<cv::Vec3b>(v, u));
      real_in_overlap += overlap.at<unsigned char>(v, u) != 0 && real;
      real_in_clear += clear.at<unsigned char>(v, u) != 0 && real;
    }
  EXPECT_EQ(real_in_overlap, cv::countNonZero(overlap));
  EXPECT_EQ(real_in_clear, 0);
  // Far from both: the footage.
  EXPECT_TRUE(near_background(png.at<cv::Vec3b>(5, 5)));
}

// --unit describes the character's file only: B in metres with --unit m, A in mm as `duet track`
// writes it, still meet in the image (were A read in metres too it would stand 1000× too far).
TEST_F(CompositeCli, UnitAppliesToTheCharacterOnly) {
  const BodyVertexMatrix in_metres = kCharacterBody / 1000.0;
  write_body(dir_ / "b_m.csv", in_metres, 6, 30.0);
  const fs::path out = dir_ / "metres.mp4";
  std::string output;
  ASSERT_EQ(run_command(composite_command(
                            "--video " + quoted(video_) + " --camera " + quoted(dir_ / "cam.json") +
                                " --character " + quoted(dir_ / "b_m.csv") + " --unit m --person " +
                                quoted(dir_ / "a.csv") + " --json --out " + quoted(out),
                            true),
                        &output),
            0)
      << output;
  const auto report = nlohmann::json::parse(output);
  EXPECT_GT(report["mean_character_fraction"].get<double>(), 0.01);
  EXPECT_GT(report["mean_occluded_fraction"].get<double>(), 0.0);
}

TEST_F(CompositeCli, MissingVideoFailsWithoutOutput) {
  const fs::path out = dir_ / "out.mp4";
  std::string log;
  const std::string args = "--video " + quoted(dir_ / "missing.avi") + " --camera " +
                           quoted(dir_ / "cam.json") + " --character " + quoted(dir_ / "b.csv") +
                           " --out " + quoted(out);
  EXPECT_NE(run_command(composite_command(args), &log), 0) << log;
  EXPECT_NE(log.find("missing.avi"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir_ / "out.avi"));
}

TEST_F(CompositeCli, WrongSizeSilhouettesFailWithoutOutput) {
  fs::create_directories(dir_ / "small");
  const cv::Mat small(60, 80, CV_8U, cv::Scalar(255));
  for (int f = 0; f < 3; ++f)
    ASSERT_TRUE(cv::imwrite((dir_ / "small" / cv::format("frame_%06d.png", f)).string(), small));
  const fs::path out = dir_ / "out.mp4";
  std::string log;
  EXPECT_NE(
      run_command(composite_command(base_args(out) + " --silhouettes " + quoted(dir_ / "small") +
                                    " --frames-dir " + quoted(dir_ / "frames")),
                  &log),
      0)
      << log;
  EXPECT_NE(log.find("silhouettes"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir_ / "out.avi"));
  EXPECT_FALSE(fs::exists(dir_ / "frames"));
  // Only the inputs made in SetUp remain (no temporaries).
  EXPECT_EQ(entries_in(dir_.path()), 6);
}

TEST_F(CompositeCli, NanCameraFailsWithoutOutput) {
  // A hand-written file: NaN is no JSON number, so the reader must name the file.
  write_text(dir_ / "nan.json", R"({"width": 160, "height": 120,
    "K": [NaN, 0, 80, 0, 150, 60, 0, 0, 1], "dist": [0, 0, 0, 0, 0],
    "R": [1, 0, 0, 0, -1, 0, 0, 0, -1], "t": [0, 1000, 5000]})");
  const fs::path out = dir_ / "out.mp4";
  std::string log;
  const std::string args = "--video " + quoted(video_) + " --camera " + quoted(dir_ / "nan.json") +
                           " --character " + quoted(dir_ / "b.csv") + " --out " + quoted(out);
  const int status = run_command(composite_command(args), &log);
  EXPECT_NE(status, 0) << log;
  EXPECT_NE(log.find("nan.json"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CompositeCli, BadOptionsAreListedTogether) {
  const fs::path out = dir_ / "out.mp4";
  std::string log;
  EXPECT_EQ(run_command(composite_command(base_args(out) +
                                          " --shadow-opacity 2 --light 1,-1,0 --silhouettes " +
                                          quoted(dir_ / "sil") + " --height 5000"),
                        &log),
            2)
      << log;
  EXPECT_NE(log.find("--shadow-opacity"), std::string::npos) << log;
  EXPECT_NE(log.find("--height"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace duet::test
