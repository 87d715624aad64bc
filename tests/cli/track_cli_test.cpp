// `duet track` end to end: `duet synth` renders a short CMU slice through a known
// camera, `duet track --silhouettes` follows it, and the vertex CSV it writes is compared with
// synth's truth. Broken inputs (a singular camera, an undecodable video) fail with a clear
// message and leave no output behind.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "duet/body/body_model.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/motion_file.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/vision/camera.hpp"
#include "duet/vision/camera_rig.hpp"
#include "test_support.hpp"

namespace duet::test {
namespace {

namespace fs = std::filesystem;

// A body-frame model of 18_01 + 19_01 (8 states) trained through the library: the CLI's
// `train hmm` may not offer --frame body yet. The tracked slice is part of its training data:
// this test checks the command's machinery; held-out accuracy is `duet eval track`'s job.
void write_model(const fs::path& path) {
  ReadOptions read;
  read.mm_per_unit = kCmuUnitMm;
  std::vector<MotionClip> clips;
  for (const char* name : {"cmu/18_01.bvh", "cmu/19_01.bvh"}) {
    clips.push_back(resample(slice_frames(read_motion(data_dir() / name, read).clip, 1), 30.0));
  }
  MotionModelOptions options;
  options.frame = CoordinateFrame::Body;
  options.hmm.states = 8;
  options.hmm.baum_welch.max_iterations = 20;
  save_motion_model(path, train_motion_model(clips, options));
}

// 320×240, f = 300 px, 4 m from the origin at 45° from +Z (the facing after --place 0,0,0):
// oblique, so front and back do not give the same silhouette.
Camera oblique_camera() {
  return look_at_camera(320, 240, 300.0, Eigen::Vector3d(2830.0, 1500.0, 2830.0),
                        Eigen::Vector3d(0.0, 900.0, 0.0));
}

int entries_in(const fs::path& folder) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    (void)entry;
    ++n;
  }
  return n;
}

TEST(TrackCli, FollowsSynthesisedSilhouettes) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir dir;
  write_model(dir / "model.json");
  write_camera(dir / "cam.json", oblique_camera());
  std::string output;
  // 120 fps source without its T-pose, resampled to 30 fps; 12 frames (0.4 s of walking).
  ASSERT_EQ(
      run_command(duet_command("synth --motion " + quoted(data_dir() / "cmu/18_01.bvh") +
                               " --unit cmu --drop-first 1 --camera " + quoted(dir / "cam.json") +
                               " --place 0,0,0 --frames 12 " + "--out " + quoted(dir / "synth")),
                  &output),
      0)
      << output;
  ASSERT_EQ(
      run_command(stdout_only(duet_command(
                      "track --silhouettes " + quoted(dir / "synth/silhouettes") + " --camera " +
                      quoted(dir / "cam.json") + " --model " + quoted(dir / "model.json") +
                      " --layers 6 --particles 128 --seed 2 --init 0,0,0 --json " + "--out " +
                      quoted(dir / "a.csv"))),
                  &output),
      0)
      << output;
  const auto report = nlohmann::json::parse(output);
  EXPECT_EQ(report["frames"], 12);
  EXPECT_EQ(report["evaluations"], 12 * 6 * 128);
  EXPECT_GT(report["evaluations_per_s"].get<double>(), 0.0);

  std::vector<std::string> warnings;
  const MotionClip estimate = read_pose_csv(dir / "a.csv", ReadOptions{}, warnings);
  const MotionClip truth = read_pose_csv(dir / "synth/truth.csv", ReadOptions{}, warnings);
  ASSERT_EQ(estimate.frames(), 12);
  ASSERT_EQ(estimate.points(), kBodyVertexCount);
  const MotionClip points = read_pose_csv(dir / "a.points.csv", ReadOptions{}, warnings);
  EXPECT_EQ(points.frames(), 12);
  ReadOptions read;
  read.mm_per_unit = kCmuUnitMm;
  // The model's point set: every point the BVH reader gives for 18_01 (joints and end sites).
  EXPECT_EQ(points.points(), read_motion(data_dir() / "cmu/18_01.bvh", read).clip.points());
  const Eigen::VectorXd error = mean_vertex_error_mm(estimate, truth);
  // 150 mm, as tests/track/body_tracker_test.cpp: a lost track (> 400 mm) or a body turned
  // round (> 300 mm) is far above it; a 6 × 128 filter with 8 states following a walk from a
  // known start is well below it.
  EXPECT_LT(error.mean(), 150.0) << "per-frame errors " << error.transpose();
}

// No --init: the start comes from the silhouettes (foot point on the floor, heading from the
// walk's direction); --start-frame 4 starts at the fifth frame and the outputs begin there.
TEST(TrackCli, StartsByItselfAndAtALaterFrame) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir dir;
  write_model(dir / "model.json");
  write_camera(dir / "cam.json", oblique_camera());
  std::string output;
  ASSERT_EQ(
      run_command(duet_command("synth --motion " + quoted(data_dir() / "cmu/18_01.bvh") +
                               " --unit cmu --drop-first 1 --camera " + quoted(dir / "cam.json") +
                               " --place 0,0,0 --frames 16 " + "--out " + quoted(dir / "synth")),
                  &output),
      0)
      << output;
  std::vector<std::string> warnings;
  const MotionClip truth = read_pose_csv(dir / "synth/truth.csv", ReadOptions{}, warnings);
  for (const long start_frame : {0L, 4L}) {
    const fs::path out = dir / fmt::format("a{}.csv", start_frame);
    ASSERT_EQ(
        run_command(stdout_only(duet_command(
                        "track --silhouettes " + quoted(dir / "synth/silhouettes") + " --camera " +
                        quoted(dir / "cam.json") + " --model " + quoted(dir / "model.json") +
                        " --layers 6 --particles 128 --seed 2 " +
                        fmt::format("--start-frame {} --json --out ", start_frame) + quoted(out))),
                    &output),
        0)
        << output;
    const auto report = nlohmann::json::parse(output);
    EXPECT_EQ(report["frames"], 16 - start_frame);
    EXPECT_EQ(report["start_frame"], start_frame);
    EXPECT_TRUE(report["start"]["heading_from_motion"].get<bool>()) << output;
    const MotionClip estimate = read_pose_csv(out, ReadOptions{}, warnings);
    ASSERT_EQ(estimate.frames(), 16 - start_frame);
    const Eigen::VectorXd error = mean_vertex_error_mm(
        estimate, slice_frames(truth, start_frame, truth.frames() - start_frame));
    // 200 mm: as the known-start test's 150 mm, with room for a start found in the image (the
    // foot point is a foot's edge, not the root). A body turned round or a lost track is above.
    EXPECT_LT(error.mean(), 200.0) << "start frame " << start_frame << ": " << error.transpose();
  }
  EXPECT_NE(run_command(duet_command("track --silhouettes " + quoted(dir / "synth/silhouettes") +
                                     " --camera " + quoted(dir / "cam.json") + " --model " +
                                     quoted(dir / "model.json") + " --start-frame 16 --out " +
                                     quoted(dir / "late.csv")),
                        &output),
            0);
  EXPECT_THAT(output, ::testing::HasSubstr("--start-frame 16 is past the end"));
  EXPECT_FALSE(fs::exists(dir / "late.csv"));
}

TEST(TrackCli, SingularCameraIsRejectedAndNothingIsWritten) {
  TempDir dir;
  write_text(dir / "cam.json", R"({"width": 320, "height": 240,
    "K": [0, 0, 160, 0, 0, 120, 0, 0, 1], "dist": [0, 0, 0, 0, 0],
    "R": [1, 0, 0, 0, -1, 0, 0, 0, -1], "t": [0, 900, 4000]})");
  fs::create_directories(dir / "sil");
  write_text(dir / "model.json", "{}");
  std::string output;
  const int status =
      run_command(duet_command("track --silhouettes " + quoted(dir / "sil") + " --camera " +
                               quoted(dir / "cam.json") + " --model " + quoted(dir / "model.json") +
                               " --out " + quoted(dir / "a.csv")),
                  &output);
  EXPECT_NE(status, 0);
  EXPECT_THAT(output, ::testing::HasSubstr("cam.json"));
  EXPECT_FALSE(fs::exists(dir / "a.csv"));
  EXPECT_FALSE(fs::exists(dir / "a.points.csv"));
}

TEST(TrackCli, UndecodableVideoIsAnUnreadableInput) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir dir;
  write_model(dir / "model.json");
  write_camera(dir / "cam.json", oblique_camera());
  write_text(dir / "clip.avi", "this is not a video\n");
  std::string output;
  // Exit status 3: an input file that cannot be read (src/cli/main.cpp).
  EXPECT_EQ(run_command(duet_command("track --video " + quoted(dir / "clip.avi") + " --camera " +
                                     quoted(dir / "cam.json") + " --model " +
                                     quoted(dir / "model.json") + " --overlay " +
                                     quoted(dir / "o.avi") + " --out " + quoted(dir / "a.csv")),
                        &output),
            3)
      << output;
  EXPECT_THAT(output, ::testing::HasSubstr("clip.avi"));
  EXPECT_EQ(entries_in(dir.path()), 3);  // model.json, cam.json, clip.avi: no output, no temp
}

TEST(TrackCli, BadOptionsAreListedTogether) {
  std::string output;
  EXPECT_EQ(
      run_command(duet_command("track --video a.avi --frames b --camera c.json --model "
                               "m.json --particles 1 --roi 1,2,3 --edge-weight -1 "
                               "--survival-rate 1.5 --start-frame -2 --fps 0 --scale-sigma -1 "
                               "--out a.csv"),
                  &output),
      2);
  EXPECT_THAT(output, ::testing::HasSubstr("exactly one of"));
  EXPECT_THAT(output, ::testing::HasSubstr("--particles"));
  EXPECT_THAT(output, ::testing::HasSubstr("--roi"));
  EXPECT_THAT(output, ::testing::HasSubstr("--edge-weight must be finite and ≥ 0, got -1"));
  EXPECT_THAT(output, ::testing::HasSubstr("--survival-rate must be in (0, 1), got 1.5"));
  EXPECT_THAT(output, ::testing::HasSubstr("--start-frame must be ≥ 0, got -2"));
  EXPECT_THAT(output, ::testing::HasSubstr("--fps must be positive, got 0"));
  EXPECT_THAT(output, ::testing::HasSubstr("--scale-sigma must be finite and ≥ 0, got -1"));
}

TEST(EvalTrackCli, BadOptionsAreListedTogether) {
  std::string output;
  EXPECT_EQ(run_command(duet_command("eval track --motion a.bvh --model m.json --conditions some "
                                     "--start guess"),
                        &output),
            2);
  EXPECT_THAT(output, ::testing::HasSubstr("--conditions is standard or own, got 'some'"));
  EXPECT_THAT(output, ::testing::HasSubstr("--start is auto or truth, got 'guess'"));
  EXPECT_EQ(run_command(duet_command("eval track --motion a.bvh --model m.json --camera c.json "
                                     "--noise 0.1"),
                        &output),
            2);
  EXPECT_THAT(output, ::testing::HasSubstr("--camera needs --conditions own"));
  EXPECT_THAT(output, ::testing::HasSubstr("--noise and --blur need --conditions own"));
}

}  // namespace
}  // namespace duet::test
