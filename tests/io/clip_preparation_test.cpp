// Clip preparation: an added rest pose at frame 0 is found (synthetic cases that pass or fail
// one condition at a time; every CMU BVH file has one, no Bandai Namco or hhi file does), the
// flags do exactly what they say, aligned clips stay aligned, and options list every problem.
#include "duet/io/clip_preparation.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "duet/io/error.hpp"
#include "duet/io/hhi.hpp"
#include "duet/io/motion_file.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// A person walking along +Z at 10 mm a frame, arms hanging and swinging a little, with the
// CMU BVH point names (Y up; shoulders 360 mm apart at 1400 mm; arms 550 mm long).
enum class FirstFrame { Capture, TPose, TPoseOneArm, Spike };

MotionClip walker(Eigen::Index frames, FirstFrame first) {
  MotionClip clip;
  clip.point_names = {"Hips", "LeftArm", "LeftHand", "RightArm", "RightHand", "Head"};
  clip.fps = 120.0;
  clip.positions_mm.resize(frames, 3 * clip.points());
  for (Eigen::Index f = 0; f < frames; ++f) {
    const double z = 10.0 * static_cast<double>(f);
    const double swing = 60.0 * std::sin(0.1 * static_cast<double>(f));
    const std::vector<Eigen::Vector3d> points = {
        {0, 950, z},     {180, 1400, z},         {200, 860, z + swing},
        {-180, 1400, z}, {-200, 860, z - swing}, {0, 1650, z}};
    for (std::size_t p = 0; p < points.size(); ++p)
      clip.positions_mm.row(f).segment<3>(3 * static_cast<Eigen::Index>(p)) = points[p];
  }
  auto set = [&](const char* name, const Eigen::Vector3d& v) {
    clip.positions_mm.row(0).segment<3>(3 * clip.index_of(name)) = v;
  };
  switch (first) {
    case FirstFrame::Capture:
      break;
    case FirstFrame::TPose:  // both arms straight out at shoulder height, 300 mm off the path
      set("LeftHand", {730, 1400, 300});
      set("RightHand", {-730, 1400, 300});
      set("LeftArm", {180, 1400, 300});
      set("RightArm", {-180, 1400, 300});
      set("Hips", {0, 950, 300});
      set("Head", {0, 1650, 300});
      break;
    case FirstFrame::TPoseOneArm:  // the same jump, the right arm down
      set("LeftHand", {730, 1400, 300});
      set("RightHand", {-200, 860, 300});
      set("LeftArm", {180, 1400, 300});
      set("RightArm", {-180, 1400, 300});
      set("Hips", {0, 950, 300});
      set("Head", {0, 1650, 300});
      break;
    case FirstFrame::Spike:  // far from frame 1, arms down
      for (Eigen::Index p = 0; p < clip.points(); ++p) clip.positions_mm(0, 3 * p + 2) += 300.0;
      break;
  }
  return clip;
}

TEST(RestPose, FoundWhenFarAndArmsOut) {
  const RestPoseEvidence e = examine_first_frame(walker(300, FirstFrame::TPose));
  EXPECT_TRUE(e.is_rest_pose);
  EXPECT_TRUE(e.far_from_next);
  EXPECT_TRUE(e.arms_out);
  // Typical step: every point moves 10 mm along Z, the hands also swing (≤ 6 mm a frame), so
  // the median lies in [10, 10 + 2·6/6]; the jump is over 290 mm for every point.
  EXPECT_GE(e.typical_step_mm, 10.0);
  EXPECT_LE(e.typical_step_mm, 12.0);
  EXPECT_GT(e.jump_mm, 290.0);
  EXPECT_NEAR(e.left_arm_elevation_deg, 0.0, 1e-9);
  EXPECT_NEAR(e.right_arm_elevation_deg, 0.0, 1e-9);
}

struct NotARestPose {
  const char* what;
  MotionClip clip;
};

class NotRestPose : public ::testing::TestWithParam<int> {};

std::vector<NotARestPose> not_rest_poses() {
  std::vector<NotARestPose> cases;
  cases.push_back({"capture", walker(300, FirstFrame::Capture)});
  cases.push_back({"one arm out", walker(300, FirstFrame::TPoseOneArm)});
  cases.push_back({"spike with arms down", walker(300, FirstFrame::Spike)});
  {
    // Starts in a T-pose and keeps it: arms out, but frame 0 is not far from frame 1.
    MotionClip still = walker(300, FirstFrame::TPose);
    for (Eigen::Index f = 1; f < still.frames(); ++f) {
      still.positions_mm.row(f) = still.positions_mm.row(0);
      still.positions_mm.row(f).array() += 0.5 * static_cast<double>(f % 3);
    }
    cases.push_back({"held T-pose", still});
  }
  {
    // The T-pose jump, but the capture itself moves as fast (a 300 mm step every frame).
    MotionClip fast = walker(300, FirstFrame::TPose);
    for (Eigen::Index f = 1; f < fast.frames(); ++f)
      for (Eigen::Index p = 0; p < fast.points(); ++p)
        fast.positions_mm(f, 3 * p + 2) += 290.0 * static_cast<double>(f);
    cases.push_back({"fast capture", fast});
  }
  {
    MotionClip missing = walker(300, FirstFrame::TPose);
    missing.positions_mm(0, 3 * missing.index_of("LeftHand")) = kNan;
    cases.push_back({"wrist missing at frame 0", missing});
  }
  {
    MotionClip renamed = walker(300, FirstFrame::TPose);
    renamed.point_names = {"a", "b", "c", "d", "e", "f"};
    cases.push_back({"no known arm points", renamed});
  }
  cases.push_back({"two frames", walker(2, FirstFrame::TPose)});
  return cases;
}

TEST_P(NotRestPose, IsNotFound) {
  const NotARestPose c = not_rest_poses()[static_cast<std::size_t>(GetParam())];
  SCOPED_TRACE(c.what);
  EXPECT_FALSE(examine_first_frame(c.clip).is_rest_pose);
  const PreparedClip prepared = prepare_motion_clip(c.clip, "x.bvh");
  EXPECT_EQ(prepared.dropped_first, 0);
  EXPECT_FALSE(prepared.rest_pose_dropped);
  EXPECT_EQ(prepared.clip.frames(), c.clip.frames());
}
INSTANTIATE_TEST_SUITE_P(Cases, NotRestPose, ::testing::Range(0, 8));

TEST(PrepareClip, DropsAFoundRestPoseWithAWarningNamingTheFile) {
  const MotionClip clip = walker(300, FirstFrame::TPose);
  const PreparedClip prepared = prepare_motion_clip(clip, "walker.bvh");
  EXPECT_TRUE(prepared.rest_pose_dropped);
  EXPECT_EQ(prepared.dropped_first, 1);
  ASSERT_EQ(prepared.clip.frames(), 299);
  EXPECT_TRUE(prepared.clip.positions_mm.row(0).isApprox(clip.positions_mm.row(1)));
  ASSERT_EQ(prepared.warnings.size(), 1u);
  EXPECT_THAT(prepared.warnings[0], HasSubstr("walker.bvh: frame 0 is an added rest pose"));
}

TEST(PrepareClip, AnExplicitDropFirstIsExactAndSkipsDetection) {
  const MotionClip clip = walker(300, FirstFrame::TPose);
  for (const Eigen::Index n : {Eigen::Index{0}, Eigen::Index{1}, Eigen::Index{3}}) {
    ClipPreparationOptions options;
    options.drop_first = n;
    const PreparedClip prepared = prepare_motion_clip(clip, "walker.bvh", options);
    EXPECT_EQ(prepared.dropped_first, n);
    EXPECT_FALSE(prepared.rest_pose_dropped);
    EXPECT_TRUE(prepared.warnings.empty());
    ASSERT_EQ(prepared.clip.frames(), 300 - n);
    EXPECT_TRUE(prepared.clip.positions_mm.row(0).isApprox(clip.positions_mm.row(n)));
  }
  ClipPreparationOptions all;
  all.drop_first = 300;
  try {
    prepare_motion_clip(clip, "walker.bvh", all);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("walker.bvh"));
    EXPECT_THAT(e.what(), HasSubstr("300"));
  }
}

TEST(PrepareClip, KeepRestPoseKeepsFrameZero) {
  const MotionClip clip = walker(300, FirstFrame::TPose);
  ClipPreparationOptions options;
  options.keep_rest_pose = true;
  const PreparedClip prepared = prepare_motion_clip(clip, "walker.bvh", options);
  EXPECT_EQ(prepared.clip.frames(), 300);
  EXPECT_FALSE(prepared.rest_pose_dropped);
}

TEST(PrepareClip, FillsGapsWithAWarningAndResamples) {
  MotionClip clip = walker(121, FirstFrame::Capture);
  clip.positions_mm(10, 3 * clip.index_of("Head") + 1) = kNan;
  clip.positions_mm(11, 3 * clip.index_of("Head") + 1) = kNan;
  ClipPreparationOptions options;
  options.fps = 30.0;
  const PreparedClip prepared = prepare_motion_clip(clip, "gappy.bvh", options);
  ASSERT_EQ(prepared.warnings.size(), 1u);
  EXPECT_EQ(prepared.warnings[0],
            "gappy.bvh: filled 2 missing point-frames in 1 gaps by interpolation");
  EXPECT_EQ(prepared.gaps.filled_samples, 2);
  EXPECT_EQ(prepared.clip.fps, 30.0);
  // 121 frames at 120 fps span 1 s: 31 frames at 30 fps, frame k at source frame 4k.
  ASSERT_EQ(prepared.clip.frames(), 31);
  EXPECT_NEAR(prepared.clip.positions_mm(5, 2), clip.positions_mm(20, 2), 1e-9);

  ClipPreparationOptions no_fill;
  no_fill.fill_gaps = false;
  const PreparedClip raw = prepare_motion_clip(clip, "gappy.bvh", no_fill);
  EXPECT_TRUE(raw.warnings.empty());
  EXPECT_TRUE(std::isnan(raw.clip.positions_mm(10, 3 * clip.index_of("Head") + 1)));
  EXPECT_EQ(raw.clip.fps, 120.0);
}

TEST(PrepareClip, AlignedClipsDropFrameZeroTogether) {
  const std::vector<PreparedClip> prepared = prepare_aligned_clips(
      {walker(300, FirstFrame::TPose), walker(300, FirstFrame::Capture)}, {"a.bvh", "b.bvh"});
  ASSERT_EQ(prepared.size(), 2u);
  EXPECT_EQ(prepared[0].clip.frames(), 299);
  EXPECT_EQ(prepared[1].clip.frames(), 299);
  EXPECT_TRUE(prepared[0].rest_pose.is_rest_pose);
  EXPECT_FALSE(prepared[1].rest_pose.is_rest_pose);
  ASSERT_EQ(prepared[1].warnings.size(), 1u);
  EXPECT_THAT(prepared[1].warnings[0], HasSubstr("b.bvh: frame 0 dropped as well"));
  EXPECT_THAT(prepared[1].warnings[0], HasSubstr("a.bvh"));
}

TEST(PrepareClip, ValidateListsEveryProblem) {
  ClipPreparationOptions options;
  options.drop_first = -1;
  options.fps = 0.0;
  options.rest_pose.jump_ratio = 0.5;
  options.rest_pose.max_arm_elevation_deg = 120.0;
  const std::vector<std::string> problems = options.problems();
  ASSERT_EQ(problems.size(), 4u);
  EXPECT_EQ(problems[0], "drop_first must be ≥ 0, got -1");
  EXPECT_EQ(problems[1], "fps must be > 0, got 0");
  EXPECT_EQ(problems[2], "rest_pose: jump_ratio must be > 1, got 0.5");
  EXPECT_THAT(problems[3], HasSubstr("rest_pose: max_arm_elevation_deg must be in (0, 90]"));
  EXPECT_TRUE(ClipPreparationOptions{}.problems().empty());
  try {
    options.validate();
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "clip preparation: " + problems[0] + "; " + problems[1] +
                                         "; " + problems[2] + "; " + problems[3]);
  }
  EXPECT_THROW(prepare_motion_clip(walker(10, FirstFrame::Capture), "x", options), InvalidArgument);
  EXPECT_THROW(examine_first_frame(walker(10, FirstFrame::Capture), options.rest_pose),
               InvalidArgument);
}

// Real files: the CMU BVH conversion added a T-pose to every file; the capture after it and
// the other data sets have none.
std::vector<fs::path> files_in(const fs::path& folder, const std::string& extension) {
  std::vector<fs::path> files;
  if (!fs::is_directory(folder)) return files;
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.path().extension() == extension) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(RestPoseRealData, EveryCmuFileHasOneAtFrameZeroOnly) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  ReadOptions cmu;
  cmu.mm_per_unit = kCmuUnitMm;
  const auto files = files_in(test::data_dir() / "cmu", ".bvh");
  ASSERT_EQ(files.size(), 10u);
  for (const fs::path& path : files) {
    SCOPED_TRACE(path.filename().string());
    const MotionClip clip = read_motion(path, cmu).clip;
    const RestPoseEvidence e = examine_first_frame(clip);
    EXPECT_TRUE(e.is_rest_pose) << fmt::format("jump {} mm, median step {} mm, arms out {}",
                                               e.jump_mm, e.typical_step_mm, e.arms_out);
    EXPECT_FALSE(examine_first_frame(slice_frames(clip, 1)).is_rest_pose);
  }
}

TEST(RestPoseRealData, NoBandaiNamcoFileHasOne) {
  DUET_REQUIRE_DATA("bandai/dataset-1");
  ReadOptions cm;
  cm.mm_per_unit = 10.0;
  std::vector<fs::path> files = files_in(test::data_dir() / "bandai" / "dataset-1", ".bvh");
  const auto more = files_in(test::data_dir() / "bandai" / "dataset-2", ".bvh");
  files.insert(files.end(), more.begin(), more.end());
  ASSERT_GE(files.size(), 300u);
  for (const fs::path& path : files) {
    SCOPED_TRACE(path.filename().string());
    const RestPoseEvidence e = examine_first_frame(read_motion(path, cm).clip);
    EXPECT_TRUE(e.arms_found);
    EXPECT_FALSE(e.is_rest_pose) << fmt::format("jump {} mm, median step {} mm", e.jump_mm,
                                                e.typical_step_mm);
  }
}

TEST(RestPoseRealData, NoHhiRecordingHasOne) {
  DUET_REQUIRE_DATA("hhi/annotation.txt");
  ReadOptions lenient;
  lenient.lenient = true;  // two shaking files end in a cut line
  int users = 0;
  for (const hhi::Recording& r : hhi::list_recordings(test::data_dir() / "hhi")) {
    for (const auto& path : r.user_files) {
      SCOPED_TRACE(path.string());
      std::vector<std::string> warnings;
      const RestPoseEvidence e = examine_first_frame(hhi::read_user(path, lenient, warnings));
      EXPECT_TRUE(e.arms_found);
      EXPECT_FALSE(e.is_rest_pose);
      ++users;
    }
  }
  EXPECT_EQ(users, 72);
}

}  // namespace
}  // namespace duet
