// BVH reader and writer: the real CMU files (pinned facts from ../shared/data/README.md), hand
// fixtures with other channel orders and line ends, round trips, the broken-file corpus and
// lenient mode.
#include "duet/io/bvh.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <string>
#include <vector>

#include "duet/io/error.hpp"
#include "duet/io/skeleton.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

using ::testing::HasSubstr;

SkeletalMotion parse_text(const std::string& text, ReadOptions options = {},
                          std::vector<std::string>* warnings_out = nullptr) {
  std::vector<std::string> warnings;
  SkeletalMotion motion = parse_bvh(text, "test.bvh", options, warnings);
  if (warnings_out != nullptr) *warnings_out = warnings;
  return motion;
}

SkeletalMotion read_file(const std::filesystem::path& path, ReadOptions options = {},
                         std::vector<std::string>* warnings_out = nullptr) {
  std::vector<std::string> warnings;
  SkeletalMotion motion = read_bvh(path, options, warnings);
  if (warnings_out != nullptr) *warnings_out = warnings;
  return motion;
}

// Hierarchies equal exactly in structure; offsets within 1e-6 because the writer prints 6
// decimals (the inputs here have at most 5, so they come back exactly up to rounding).
void expect_same_hierarchy(const Skeleton& a, const Skeleton& b) {
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (std::size_t j = 0; j < a.joints.size(); ++j) {
    SCOPED_TRACE(a.joints[j].name);
    EXPECT_EQ(a.joints[j].name, b.joints[j].name);
    EXPECT_EQ(a.joints[j].parent, b.joints[j].parent);
    EXPECT_EQ(a.joints[j].end_site, b.joints[j].end_site);
    EXPECT_EQ(a.joints[j].channels, b.joints[j].channels);
    EXPECT_LT((a.joints[j].offset - b.joints[j].offset).cwiseAbs().maxCoeff(), 1e-6);
  }
}

// The round-trip requirement: every channel within 1e-4 (the writer's 6 decimals give
// at most 5e-7).
void expect_round_trip(const SkeletalMotion& original) {
  const std::string text = format_bvh(original);
  ReadOptions options;
  options.mm_per_unit = original.mm_per_unit;
  const SkeletalMotion again = parse_text(text, options);
  expect_same_hierarchy(original.skeleton, again.skeleton);
  EXPECT_EQ(again.fps, original.fps);
  EXPECT_EQ(again.mm_per_unit, original.mm_per_unit);
  ASSERT_EQ(again.channel_values.rows(), original.channel_values.rows());
  ASSERT_EQ(again.channel_values.cols(), original.channel_values.cols());
  if (original.channel_values.size() > 0) {
    EXPECT_LE((again.channel_values - original.channel_values).cwiseAbs().maxCoeff(), 1e-4);
  }
}

// ---- The CMU files -------------------------------------------------------------------------

struct CmuFile {
  const char* name;
  Eigen::Index frames;
  double first_x;     // channel 0 of frame 0 (Xposition of the T-pose), as printed in the file
  double last_value;  // the last channel of the last frame
};

class CmuBvh : public ::testing::TestWithParam<CmuFile> {};

const std::vector<std::string>& cmu_joint_names() {
  static const std::vector<std::string> names = {"Hips",
                                                 "LHipJoint",
                                                 "LeftUpLeg",
                                                 "LeftLeg",
                                                 "LeftFoot",
                                                 "LeftToeBase",
                                                 "LeftToeBase_End",
                                                 "RHipJoint",
                                                 "RightUpLeg",
                                                 "RightLeg",
                                                 "RightFoot",
                                                 "RightToeBase",
                                                 "RightToeBase_End",
                                                 "LowerBack",
                                                 "Spine",
                                                 "Spine1",
                                                 "Neck",
                                                 "Neck1",
                                                 "Head",
                                                 "Head_End",
                                                 "LeftShoulder",
                                                 "LeftArm",
                                                 "LeftForeArm",
                                                 "LeftHand",
                                                 "LeftFingerBase",
                                                 "LeftHandIndex1",
                                                 "LeftHandIndex1_End",
                                                 "LThumb",
                                                 "LThumb_End",
                                                 "RightShoulder",
                                                 "RightArm",
                                                 "RightForeArm",
                                                 "RightHand",
                                                 "RightFingerBase",
                                                 "RightHandIndex1",
                                                 "RightHandIndex1_End",
                                                 "RThumb",
                                                 "RThumb_End"};
  return names;
}

TEST_P(CmuBvh, MatchesTheDataReadme) {
  const CmuFile& file = GetParam();
  const std::string rel = std::string("cmu/") + file.name;
  DUET_REQUIRE_DATA(rel);
  std::vector<std::string> warnings;
  const SkeletalMotion motion = read_file(test::data_dir() / rel, {}, &warnings);

  EXPECT_EQ(motion.channel_values.rows(), file.frames);
  EXPECT_EQ(motion.fps, 120.0);  // Frame Time .0083333 is 1/120 to its printed digits
  EXPECT_EQ(motion.skeleton.channel_count(), 96);
  EXPECT_EQ(motion.channel_values.cols(), 96);

  std::vector<std::string> names;
  int joints = 0;
  for (const Joint& joint : motion.skeleton.joints) {
    names.push_back(joint.name);
    if (!joint.end_site) ++joints;
  }
  EXPECT_EQ(names, cmu_joint_names());
  EXPECT_EQ(joints, 31);  // ROOT Hips + 30 JOINTs

  using C = Channel;
  const Joint& root = motion.skeleton.joints[0];
  EXPECT_EQ(root.parent, -1);
  EXPECT_EQ(root.channels, (std::vector<Channel>{C::Xposition, C::Yposition, C::Zposition,
                                                 C::Zrotation, C::Yrotation, C::Xrotation}));
  for (std::size_t j = 1; j < motion.skeleton.joints.size(); ++j) {
    const Joint& joint = motion.skeleton.joints[j];
    SCOPED_TRACE(joint.name);
    const std::vector<Channel> expected =
        joint.end_site ? std::vector<Channel>{}
                       : std::vector<Channel>{C::Zrotation, C::Yrotation, C::Xrotation};
    EXPECT_EQ(joint.channels, expected);
  }

  EXPECT_EQ(motion.channel_values(0, 0), file.first_x);
  EXPECT_EQ(motion.channel_values(file.frames - 1, 95), file.last_value);

  // Units are guessed (BVH does not say) and the guess is reported.
  EXPECT_EQ(motion.mm_per_unit, kCmuUnitMm);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("assuming cmu (56.444 mm)"));
  EXPECT_THAT(warnings[0], HasSubstr(file.name));
}

TEST_P(CmuBvh, GivenUnitIsUsedWithoutWarning) {
  const std::string rel = std::string("cmu/") + GetParam().name;
  DUET_REQUIRE_DATA(rel);
  ReadOptions options;
  options.mm_per_unit = 25.4;
  std::vector<std::string> warnings;
  const SkeletalMotion motion = read_file(test::data_dir() / rel, options, &warnings);
  EXPECT_EQ(motion.mm_per_unit, 25.4);
  EXPECT_TRUE(warnings.empty());
}

TEST_P(CmuBvh, RoundTripsThroughTheWriter) {
  const std::string rel = std::string("cmu/") + GetParam().name;
  DUET_REQUIRE_DATA(rel);
  expect_round_trip(read_file(test::data_dir() / rel));
}

INSTANTIATE_TEST_SUITE_P(Files, CmuBvh,
                         ::testing::Values(CmuFile{"18_01.bvh", 304, 9.2465, 2.4612},
                                           CmuFile{"19_01.bvh", 304, 12.9134, 3.8092},
                                           CmuFile{"22_14.bvh", 708, 11.5568, 4.8765},
                                           CmuFile{"23_14.bvh", 708, 14.4426, 1.8785}),
                         [](const auto& param) {
                           std::string name = param.param.name;
                           return name.substr(0, name.find('.'));
                         });

// ---- Hand-made fixtures --------------------------------------------------------------------

TEST(BvhFixture, ReadsOtherChannelOrdersCrlfTabsAndExponents) {
  const SkeletalMotion motion = read_file(test::fixtures_dir() / "bvh/mixed_orders_crlf.bvh");
  const auto& joints = motion.skeleton.joints;
  using C = Channel;
  ASSERT_EQ(joints.size(), 9u);
  EXPECT_EQ(joints[0].channels, (std::vector<Channel>{C::Zposition, C::Xposition, C::Yposition,
                                                      C::Xrotation, C::Zrotation, C::Yrotation}));
  EXPECT_EQ(joints[1].channels, (std::vector<Channel>{C::Yrotation, C::Xrotation, C::Zrotation}));
  EXPECT_EQ(joints[2].name, "Neck");
  EXPECT_EQ(joints[2].channels.size(), 6u);  // a non-root joint with 6 channels
  EXPECT_EQ(joints[4].channels, (std::vector<Channel>{C::Xposition, C::Yposition, C::Zposition}));
  EXPECT_EQ(joints[7].name, "Leg");
  EXPECT_EQ(joints[7].parent, 0);
  EXPECT_EQ(joints[8].name, "Leg_End");
  EXPECT_TRUE(joints[8].end_site);
  // "OFFSET 1.0 -2.5e-1 +3" and "0 1.2E+01 0.5", as written.
  EXPECT_EQ(joints[0].offset, Eigen::Vector3d(1.0, -0.25, 3.0));
  EXPECT_EQ(joints[1].offset, Eigen::Vector3d(0.0, 12.0, 0.5));
  EXPECT_EQ(motion.fps, 30.0);  // "3.3333333E-2"
  ASSERT_EQ(motion.channel_values.rows(), 4);
  ASSERT_EQ(motion.channel_values.cols(), 24);
  EXPECT_EQ(motion.channel_values(0, 13), 10.0);  // "1e1"
  EXPECT_EQ(motion.channel_values(1, 0), -1.25);  // "-1.25e0"
  EXPECT_EQ(motion.channel_values(1, 12), -0.2);  // "-2E-1"
  EXPECT_EQ(motion.channel_values(2, 0), 2.0);    // "+2", tab separated
  EXPECT_EQ(motion.channel_values(3, 23), 88.0);
}

TEST(BvhFixture, LoneCarriageReturnsReadLikeLineFeeds) {
  const SkeletalMotion lf = read_file(test::fixtures_dir() / "bvh/tiny_arm.bvh");
  const SkeletalMotion cr = read_file(test::fixtures_dir() / "bvh/tiny_arm_cr.bvh");
  expect_same_hierarchy(lf.skeleton, cr.skeleton);
  EXPECT_EQ(lf.channel_values, cr.channel_values);
  EXPECT_EQ(lf.fps, 30.0);
}

class BvhFixtureRoundTrip : public ::testing::TestWithParam<const char*> {};
TEST_P(BvhFixtureRoundTrip, KeepsHierarchyAndChannels) {
  expect_round_trip(read_file(test::fixtures_dir() / "bvh" / GetParam()));
}
INSTANTIATE_TEST_SUITE_P(Fixtures, BvhFixtureRoundTrip,
                         ::testing::Values("tiny_arm.bvh", "tiny_arm_cr.bvh",
                                           "mixed_orders_crlf.bvh"),
                         [](const auto& param) {
                           std::string name = param.param;
                           return name.substr(0, name.find('.'));
                         });

// ---- Frame rate ----------------------------------------------------------------------------

std::string one_joint_file(const std::string& frame_time) {
  return "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n"
         "End Site\n{\nOFFSET 0 30 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: " +
         frame_time + "\n1 2 3\n";
}

struct FrameTimeCase {
  const char* written;
  double fps;
};
class BvhFrameTime : public ::testing::TestWithParam<FrameTimeCase> {};
TEST_P(BvhFrameTime, SnapsToTheIntegerRateOnlyWhenThePrintedDigitsAllowIt) {
  EXPECT_EQ(parse_text(one_joint_file(GetParam().written)).fps, GetParam().fps);
}
// Integer rates whose reciprocal, rounded to the digits written, is the frame time; and
// 0.0123456789, which is 1/81 only to 9 digits, not the 10 written, so stays 1/t.
INSTANTIATE_TEST_SUITE_P(
    Cases, BvhFrameTime,
    ::testing::Values(FrameTimeCase{".0083333", 120.0}, FrameTimeCase{"0.00833", 120.0},
                      FrameTimeCase{"0.033333", 30.0}, FrameTimeCase{"0.04", 25.0},
                      FrameTimeCase{"1.25e-2", 80.0}, FrameTimeCase{"0.008333333333", 120.0},
                      FrameTimeCase{"0.0123456789", 1.0 / 0.0123456789}));

// ---- Units ---------------------------------------------------------------------------------

struct UnitCase {
  double height;  // of a two-joint skeleton standing along Y, in its own units
  const char* unit;
};
class BvhUnitGuess : public ::testing::TestWithParam<UnitCase> {};
TEST_P(BvhUnitGuess, PicksTheUnitThatMakesAnAdultHeight) {
  Skeleton skeleton;
  skeleton.joints.resize(2);
  skeleton.joints[0].name = "root";
  skeleton.joints[1].name = "top";
  skeleton.joints[1].parent = 0;
  skeleton.joints[1].offset = Eigen::Vector3d(0.0, GetParam().height, 0.0);
  const LengthUnitGuess guess = guess_length_unit(skeleton);
  EXPECT_EQ(guess.unit, GetParam().unit);
  EXPECT_EQ(guess.extent_units, GetParam().height);
}
// Each height × its unit is near 1700 mm; 1.7 m, 170 cm, 67 in (1702 mm), 30 CMU (1693 mm).
INSTANTIATE_TEST_SUITE_P(Heights, BvhUnitGuess,
                         ::testing::Values(UnitCase{1700.0, "mm"}, UnitCase{170.0, "cm"},
                                           UnitCase{1.7, "m"}, UnitCase{67.0, "inch"},
                                           UnitCase{30.0, "cmu"}, UnitCase{0.0, "mm"}));

TEST(BvhUnits, RejectsANonPositiveGivenUnit) {
  ReadOptions options;
  options.mm_per_unit = 0.0;
  EXPECT_THROW(parse_text(one_joint_file("0.01"), options), InvalidArgument);
}

// ---- Position channels on every joint ------------------------------------------------------

// Root → Hips → Spine, Hips → Leg → Foot (End Site 10 forward), 6 channels on every joint, in
// cm. `bone_channels` are the position channels of Spine, Leg and Foot: their offsets (as the
// Bandai Namco files write them: each joint's whole translation) or zeros (added to them).
// Hips' position channels, (1, 90, 2) then (1, 90, 5), never match its OFFSET (0, 50, −300).
std::string six_channel_file(bool bone_channels_repeat_offsets) {
  const char* ch = "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation";
  const std::string spine = bone_channels_repeat_offsets ? "0 60 0" : "0 0 0";
  const std::string leg = bone_channels_repeat_offsets ? "0 -45 0" : "0 0 0";
  return fmt::format(
      "HIERARCHY\nROOT Root\n{{\nOFFSET 0 0 0\n{0}\nJOINT Hips\n{{\nOFFSET 0 50 -300\n{0}\n"
      "JOINT Spine\n{{\nOFFSET 0 60 0\n{0}\nEnd Site\n{{\nOFFSET 0 0 0\n}}\n}}\n"
      "JOINT Leg\n{{\nOFFSET 0 -45 0\n{0}\nJOINT Foot\n{{\nOFFSET 0 -45 0\n{0}\nEnd Site\n{{\n"
      "OFFSET 0 0 10\n}}\n}}\n}}\n}}\n}}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n"
      "0 0 0 0 0 0 1 90 2 0 0 0 {1} 0 0 0 {2} 0 0 0 {2} 0 0 0\n"
      "0 0 0 0 0 0 1 90 5 0 0 0 {1} 0 0 0 {2} 0 0 0 {2} 0 0 0\n",
      ch, spine, leg);
}

TEST(BvhTranslations, ChannelsThatRepeatTheOffsetsReplaceThem) {
  std::vector<std::string> warnings;
  const SkeletalMotion motion = parse_text(six_channel_file(true), {}, &warnings);
  EXPECT_DOUBLE_EQ(motion.mm_per_unit, 10.0);  // 150 cm of bones, without Hips' placement
  ASSERT_THAT(warnings, ::testing::Contains(HasSubstr("whole translation")));
  const MotionClip clip = forward_kinematics(motion);
  // By hand, in mm: Hips at its channels; every bone once, not twice.
  const auto at = [&](Eigen::Index f, const char* name) {
    return clip.point(f, clip.index_of(name));
  };
  EXPECT_TRUE(at(0, "Hips").isApprox(Eigen::Vector3d(10, 900, 20), 1e-12));
  EXPECT_TRUE(at(0, "Spine").isApprox(Eigen::Vector3d(10, 1500, 20), 1e-12));
  EXPECT_TRUE(at(0, "Foot").isApprox(Eigen::Vector3d(10, 0, 20), 1e-12));
  EXPECT_TRUE(at(1, "Foot_End").isApprox(Eigen::Vector3d(10, 0, 150), 1e-12));
  // Written back, the file holds offsets plus changes, and reads to the same positions.
  std::vector<std::string> again_warnings;
  const MotionClip again = forward_kinematics(parse_text(format_bvh(motion), {}, &again_warnings));
  EXPECT_TRUE(again.positions_mm.isApprox(clip.positions_mm, 1e-9));
  EXPECT_THAT(again_warnings, ::testing::Not(::testing::Contains(HasSubstr("whole translation"))));
}

TEST(BvhTranslations, ChannelsThatDoNotRepeatTheOffsetsAreAddedToThem) {
  std::vector<std::string> warnings;
  ReadOptions options;
  options.mm_per_unit = 10.0;
  const MotionClip clip =
      forward_kinematics(parse_text(six_channel_file(false), options, &warnings));
  EXPECT_THAT(warnings, ::testing::Not(::testing::Contains(HasSubstr("whole translation"))));
  const auto at = [&](const char* name) { return clip.point(0, clip.index_of(name)); };
  EXPECT_TRUE(at("Hips").isApprox(Eigen::Vector3d(10, 1400, -2980), 1e-12));  // OFFSET + channels
  EXPECT_TRUE(at("Foot").isApprox(Eigen::Vector3d(10, 500, -2980), 1e-12));
}

// ---- Writer --------------------------------------------------------------------------------

SkeletalMotion small_motion() {
  SkeletalMotion motion;
  motion.fps = 60.0;
  motion.mm_per_unit = 10.0;
  using C = Channel;
  auto add = [&](std::string name, int parent, Eigen::Vector3d offset, std::vector<Channel> ch,
                 bool end_site = false) {
    Joint joint;
    joint.name = std::move(name);
    joint.parent = parent;
    joint.offset = offset;
    joint.channels = std::move(ch);
    joint.end_site = end_site;
    motion.skeleton.joints.push_back(joint);
  };
  // Parents precede children but the order is not depth-first: B (child of the root) comes
  // between A and A's child.
  add("Root", -1, {0, 0, 0},
      {C::Xposition, C::Yposition, C::Zposition, C::Yrotation, C::Xrotation, C::Zrotation});
  add("A", 0, {1, 0, 0}, {C::Xrotation, C::Yrotation, C::Zrotation});
  add("B", 0, {-1, 0, 0}, {C::Zrotation, C::Xrotation, C::Yrotation});
  add("A1", 1, {0, 2, 0}, {C::Yrotation, C::Zrotation, C::Xrotation});
  add("A1_End", 3, {0, 1, 0}, {}, true);
  motion.channel_values.resize(2, 15);
  for (Eigen::Index f = 0; f < 2; ++f) {
    for (Eigen::Index c = 0; c < 15; ++c) {
      motion.channel_values(f, c) = static_cast<double>(100 * f + c) + 0.25;
    }
  }
  return motion;
}

TEST(BvhWriter, WritesDepthFirstAndCarriesTheChannelColumnsAlong) {
  const SkeletalMotion motion = small_motion();
  ReadOptions options;
  options.mm_per_unit = 10.0;
  const SkeletalMotion again = parse_text(format_bvh(motion), options);
  std::vector<std::string> names;
  for (const Joint& joint : again.skeleton.joints) names.push_back(joint.name);
  EXPECT_EQ(names, (std::vector<std::string>{"Root", "A", "A1", "A1_End", "B"}));
  EXPECT_EQ(again.fps, 60.0);
  // Each joint's values follow it: compare joint by joint through the channel offsets.
  const auto before = motion.skeleton.channel_offsets();
  const auto after = again.skeleton.channel_offsets();
  for (const Joint& joint : motion.skeleton.joints) {
    const int b = motion.skeleton.index_of(joint.name);
    const int a = again.skeleton.index_of(joint.name);
    ASSERT_GE(a, 0);
    EXPECT_EQ(again.skeleton.joints[static_cast<std::size_t>(a)].channels, joint.channels);
    for (std::size_t k = 0; k < joint.channels.size(); ++k) {
      for (Eigen::Index f = 0; f < 2; ++f) {
        EXPECT_EQ(
            again.channel_values(f, after[static_cast<std::size_t>(a)] + static_cast<int>(k)),
            motion.channel_values(f, before[static_cast<std::size_t>(b)] + static_cast<int>(k)));
      }
    }
  }
}

TEST(BvhWriter, RejectsWhatBvhCannotHold) {
  {
    SkeletalMotion motion = small_motion();
    motion.skeleton.joints[1].axis = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).matrix();
    EXPECT_THROW(format_bvh(motion), InvalidArgument);
  }
  {
    SkeletalMotion motion = small_motion();
    motion.skeleton.joints[2].channels.pop_back();
    motion.channel_values.conservativeResize(Eigen::NoChange, 14);
    EXPECT_THROW(format_bvh(motion), InvalidArgument);
  }
  {
    SkeletalMotion motion = small_motion();
    motion.channel_values(1, 3) = std::nan("");
    EXPECT_THROW(format_bvh(motion), InvalidArgument);
  }
  {
    SkeletalMotion motion = small_motion();
    motion.skeleton.joints[2].name = "two words";
    EXPECT_THROW(format_bvh(motion), InvalidArgument);
  }
  {
    SkeletalMotion motion = small_motion();
    motion.channel_values.conservativeResize(Eigen::NoChange, 14);
    EXPECT_THROW(format_bvh(motion), DimensionError);
  }
}

TEST(BvhWriter, WritesAtomicallyAndLeavesNothingOnFailure) {
  test::TempDir dir;
  const auto path = dir / "out.bvh";
  write_bvh(path, small_motion());
  ReadOptions options;
  options.mm_per_unit = 10.0;
  EXPECT_EQ(read_file(path, options).channel_values.rows(), 2);

  SkeletalMotion bad = small_motion();
  bad.channel_values(0, 0) = std::numeric_limits<double>::infinity();
  const auto failed = dir / "failed.bvh";
  EXPECT_THROW(write_bvh(failed, bad), InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(failed));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    ++files;
  }
  EXPECT_EQ(files, 1u);  // only out.bvh: no temporary left behind
}

TEST(BvhReader, MissingFileIsAnIoError) {
  std::vector<std::string> warnings;
  EXPECT_THROW(read_bvh(test::fixtures_dir() / "bvh/no_such_file.bvh", {}, warnings), IoError);
  EXPECT_THROW(read_bvh(test::fixtures_dir() / "bvh", {}, warnings), IoError);
}

// ---- The broken-file corpus ----------------------------------------------------------------

std::vector<std::string> bad_files() {
  std::vector<std::string> names;
  const auto dir = test::fixtures_dir() / "bad/bvh";
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".bvh") names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// Files named lenient_* have one defect --lenient works around; every other file is never
// readable.
bool lenient_readable(const std::string& name) { return name.rfind("lenient_", 0) == 0; }

class BadBvh : public ::testing::TestWithParam<std::string> {};

TEST_P(BadBvh, StrictReadThrowsParseErrorNamingFileAndLine) {
  const auto path = test::fixtures_dir() / "bad/bvh" / GetParam();
  const std::string text = test::read_text(path);
  const auto lines =
      std::count(text.begin(), text.end(), '\n') + std::count(text.begin(), text.end(), '\r') + 1;
  try {
    read_file(path);
    FAIL() << "no ParseError for " << GetParam();
  } catch (const ParseError& e) {
    const std::string message = e.what();
    EXPECT_THAT(message, HasSubstr(GetParam()));
    ASSERT_TRUE(e.where().line.has_value()) << message;
    EXPECT_GE(*e.where().line, 1);
    EXPECT_LE(*e.where().line, lines);
    EXPECT_THAT(message, HasSubstr(":" + std::to_string(*e.where().line) + ": expected"));
    EXPECT_EQ(e.lenient_could_read(), lenient_readable(GetParam())) << message;
  }
}

TEST_P(BadBvh, LenientReadsOnlyTheLenientOnes) {
  const auto path = test::fixtures_dir() / "bad/bvh" / GetParam();
  ReadOptions options;
  options.lenient = true;
  options.mm_per_unit = 10.0;  // so that every warning is about what was wrong
  if (lenient_readable(GetParam())) {
    std::vector<std::string> warnings;
    const SkeletalMotion motion = read_file(path, options, &warnings);
    EXPECT_GE(motion.channel_values.rows(), 1);
    ASSERT_FALSE(warnings.empty());
    EXPECT_THAT(warnings[0], HasSubstr(GetParam()));
  } else {
    EXPECT_THROW(read_file(path, options), ParseError);
  }
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadBvh, ::testing::ValuesIn(bad_files()), [](const auto& param) {
  std::string name = param.param.substr(0, param.param.find('.'));
  return name;
});

// Where the corpus's errors are, worked out from each file's text.
struct BadLine {
  const char* file;
  std::int64_t line;
  const char* says;
};
class BadBvhLine : public ::testing::TestWithParam<BadLine> {};
TEST_P(BadBvhLine, PointsAtTheRightLine) {
  try {
    read_file(test::fixtures_dir() / "bad/bvh" / GetParam().file);
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().line, GetParam().line) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(GetParam().says));
  }
}
INSTANTIATE_TEST_SUITE_P(
    Corpus, BadBvhLine,
    ::testing::Values(BadLine{"empty.bvh", 1, "HIERARCHY"},
                      BadLine{"four_channels.bvh", 9, "3 or 6 channels"},
                      BadLine{"channel_count_absurd.bvh", 9, "3 or 6 channels"},
                      BadLine{"duplicate_joint_names.bvh", 6, "already used at line 2"},
                      BadLine{"truncated_in_offset.bvh", 8, "the file ends"},
                      BadLine{"nan_in_frame.bvh", 20, "finite number"},
                      BadLine{"non_numeric_offset.bvh", 8, "'ten'"},
                      BadLine{"frame_too_few_values.bvh", 19, "9 values in frame 1, found 8"},
                      BadLine{"frame_too_many_values.bvh", 20, "found more"},
                      BadLine{"zero_frame_time.bvh", 18, "positive frame time"},
                      BadLine{"frames_absurd.bvh", 17, "frame count"},
                      BadLine{"two_roots.bvh", 16, "one ROOT only"},
                      BadLine{"missing_close_brace.bvh", 15, "'MOTION'"},
                      BadLine{"lenient_header_count_larger.bvh", 20, "5 frames"},
                      BadLine{"lenient_header_count_smaller.bvh", 20, "1 more data line"},
                      BadLine{"lenient_cut_last_line.bvh", 21, "cut off"}));

struct LenientCase {
  const char* file;
  Eigen::Index frames;
  std::size_t warnings;
};
class LenientBvh : public ::testing::TestWithParam<LenientCase> {};
TEST_P(LenientBvh, ReadsTheFramesThatArePresent) {
  ReadOptions options;
  options.lenient = true;
  options.mm_per_unit = 10.0;
  std::vector<std::string> warnings;
  const SkeletalMotion motion =
      read_file(test::fixtures_dir() / "bad/bvh" / GetParam().file, options, &warnings);
  EXPECT_EQ(motion.channel_values.rows(), GetParam().frames);
  EXPECT_EQ(warnings.size(), GetParam().warnings);
  // The two complete frames every lenient file starts with, as written.
  EXPECT_EQ(motion.channel_values(0, 1), 90.0);
  if (motion.channel_values.rows() > 1) {
    EXPECT_EQ(motion.channel_values(1, 8), 60.0);
  }
}
// A cut last line of a 3-frame header also leaves the header short: two warnings.
INSTANTIATE_TEST_SUITE_P(Corpus, LenientBvh,
                         ::testing::Values(LenientCase{"lenient_header_count_larger.bvh", 2, 1},
                                           LenientCase{"lenient_header_count_smaller.bvh", 1, 1},
                                           LenientCase{"lenient_cut_last_line.bvh", 2, 2},
                                           LenientCase{"lenient_cut_last_line_half_number.bvh", 2,
                                                       2}));

}  // namespace
}  // namespace duet
