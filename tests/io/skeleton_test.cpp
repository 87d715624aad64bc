// Forward kinematics: a tiny skeleton worked by hand, an ASF-style bone axis, the CMU files
// against tests/reference/fk_reference.py (quaternion FK in pure Python), and properties that
// hold for any motion (bone lengths, the two entry points agree).
#include "duet/io/skeleton.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "duet/io/bvh.hpp"
#include "duet/io/error.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

SkeletalMotion read_file(const std::filesystem::path& path, std::optional<double> mm_per_unit) {
  ReadOptions options;
  options.mm_per_unit = mm_per_unit;
  std::vector<std::string> warnings;
  return read_bvh(path, options, warnings);
}

TEST(Channel, NamesAreBvhSpellings) {
  EXPECT_STREQ(channel_name(Channel::Xposition), "Xposition");
  EXPECT_STREQ(channel_name(Channel::Yposition), "Yposition");
  EXPECT_STREQ(channel_name(Channel::Zposition), "Zposition");
  EXPECT_STREQ(channel_name(Channel::Xrotation), "Xrotation");
  EXPECT_STREQ(channel_name(Channel::Yrotation), "Yrotation");
  EXPECT_STREQ(channel_name(Channel::Zrotation), "Zrotation");
}

TEST(Skeleton, CountsAndFindsChannelsAndJoints) {
  const SkeletalMotion motion = read_file(test::fixtures_dir() / "bvh/tiny_arm.bvh", 10.0);
  EXPECT_EQ(motion.skeleton.channel_count(), 12);
  EXPECT_EQ(motion.skeleton.channel_offsets(), (std::vector<int>{0, 6, 9, 12}));
  EXPECT_EQ(motion.skeleton.index_of("Hand"), 2);
  EXPECT_EQ(motion.skeleton.index_of("Hand_End"), 3);
  EXPECT_EQ(motion.skeleton.index_of("Foot"), -1);
}

// tests/data/bvh/tiny_arm.bvh: Hips (6 channels, Z Y X) → Arm (offset 10,0,0; Z Y X) → Hand
// (offset 0,5,0; X Y Z) → End Site (2,0,0), read in cm. With Rz90: x→y, y→−x; Rx90: y→z, z→−y.
//  frame 0: all zero: the offsets summed.
//  frame 1: root at (1,2,3), root Zrot 90, Arm Xrot 90, Hand Zrot 90.
//    Arm  = (1,2,3) + Rz90·(10,0,0) = (1,12,3)
//    Hand = Arm + Rz90·Rx90·(0,5,0) = Arm + Rz90·(0,0,5) = (1,12,8)
//    End  = Hand + Rz90·Rx90·Rz90·(2,0,0) = Hand + Rz90·Rx90·(0,2,0) = Hand + (0,0,2) = (1,12,10)
//  frame 2: Arm "Zrotation Yrotation Xrotation" = 90 0 90, i.e. Rz90·Rx90 (listed order):
//    Hand = (10,0,0) + Rz90·Rx90·(0,5,0) = (10,0,5)   [Rx90·Rz90 would give (5,0,0)]
//    End  = Hand + Rz90·Rx90·(2,0,0) = Hand + (0,2,0) = (10,2,5)
struct HandCase {
  Eigen::Index frame;
  std::array<Eigen::Vector3d, 4> units;  // Hips, Arm, Hand, Hand_End
};
class TinyArmFk : public ::testing::TestWithParam<HandCase> {};
TEST_P(TinyArmFk, MatchesHandComputation) {
  const MotionClip clip =
      forward_kinematics(read_file(test::fixtures_dir() / "bvh/tiny_arm.bvh", 10.0));
  for (Eigen::Index p = 0; p < 4; ++p) {
    SCOPED_TRACE(clip.point_names[static_cast<std::size_t>(p)]);
    // cos 90° is 6e-17, not 0, in double: a few 1e-15 mm off the exact values.
    EXPECT_LT(
        (clip.point(GetParam().frame, p) - 10.0 * GetParam().units[static_cast<std::size_t>(p)])
            .norm(),
        1e-12);
  }
}
INSTANTIATE_TEST_SUITE_P(
    Frames, TinyArmFk,
    ::testing::Values(HandCase{0, {{{0, 0, 0}, {10, 0, 0}, {10, 5, 0}, {12, 5, 0}}}},
                      HandCase{1, {{{1, 2, 3}, {1, 12, 3}, {1, 12, 8}, {1, 12, 10}}}},
                      HandCase{2, {{{0, 0, 0}, {10, 0, 0}, {10, 0, 5}, {10, 2, 5}}}}));

TEST(TinyArmTransforms, RotationsAreTheHandComputedProducts) {
  const SkeletalMotion motion = read_file(test::fixtures_dir() / "bvh/tiny_arm.bvh", 10.0);
  const auto transforms = joint_transforms(motion, 1);
  ASSERT_EQ(transforms.size(), 4u);
  // Hand at frame 1: Rz90·Rx90·Rz90 maps x → z, y → −y, z → x (columns worked out by hand).
  Eigen::Matrix3d expected;
  expected << 0, 0, 1,  //
      0, -1, 0,         //
      1, 0, 0;
  EXPECT_LT((transforms[2].linear() - expected).cwiseAbs().maxCoeff(), 1e-15);
  // Translations are in source units (not mm).
  EXPECT_LT((transforms[2].translation() - Eigen::Vector3d(1, 12, 8)).norm(), 1e-14);
  EXPECT_THROW(joint_transforms(motion, 3), InvalidArgument);
  EXPECT_THROW(joint_transforms(motion, -1), InvalidArgument);
}

TEST(FkLayout, EveryJointInHierarchyOrderInMillimetres) {
  const SkeletalMotion motion = read_file(test::fixtures_dir() / "bvh/tiny_arm.bvh", 10.0);
  const MotionClip clip = forward_kinematics(motion);
  EXPECT_EQ(clip.point_names, (std::vector<std::string>{"Hips", "Arm", "Hand", "Hand_End"}));
  EXPECT_EQ(clip.fps, 30.0);
  EXPECT_EQ(clip.frames(), 3);
  EXPECT_EQ(clip.positions_mm.cols(), 12);
  validate(clip, "fk");
}

// An ASF bone frame: local = axis · R · axisᵀ. With axis = Rz90, an Xrotation of 90° turns
// about axis·x = y: Ry90 maps the child's offset (1,0,0) to (0,0,−1).
TEST(FkAxis, BoneAxisConjugatesTheRotation) {
  SkeletalMotion motion;
  motion.mm_per_unit = 1.0;
  motion.fps = 10.0;
  motion.skeleton.joints.resize(2);
  Joint& root = motion.skeleton.joints[0];
  root.name = "root";
  root.channels = {Channel::Xrotation};
  root.axis = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix();
  Joint& child = motion.skeleton.joints[1];
  child.name = "child";
  child.parent = 0;
  child.offset = Eigen::Vector3d(1, 0, 0);
  motion.channel_values = Eigen::MatrixXd::Constant(1, 1, 90.0);
  const MotionClip clip = forward_kinematics(motion);
  EXPECT_LT((clip.point(0, 1) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-15);
}

TEST(FkErrors, RejectsInconsistentMotion) {
  SkeletalMotion motion = read_file(test::fixtures_dir() / "bvh/tiny_arm.bvh", 10.0);
  SkeletalMotion wrong_columns = motion;
  wrong_columns.channel_values.conservativeResize(Eigen::NoChange, 11);
  EXPECT_THROW(forward_kinematics(wrong_columns), DimensionError);
  SkeletalMotion child_first = motion;
  child_first.skeleton.joints[1].parent = 2;
  EXPECT_THROW(forward_kinematics(child_first), InvalidArgument);
  SkeletalMotion no_unit = motion;
  no_unit.mm_per_unit = 0.0;
  EXPECT_THROW(forward_kinematics(no_unit), InvalidArgument);
}

// ---- Against the independent reference -----------------------------------------------------

const nlohmann::json& reference() {
  static const nlohmann::json json = [] {
    std::ifstream in(test::reference_dir() / "fk_reference_cmu.json");
    return nlohmann::json::parse(in);
  }();
  return json;
}

struct ReferenceCase {
  std::string section;  // "files" (under DUET_DATA) or "fixtures" (under tests/data)
  std::string file;
  std::string frame;
};
std::vector<ReferenceCase> reference_cases() {
  std::vector<ReferenceCase> cases;
  for (const char* section : {"files", "fixtures"}) {
    for (const auto& [file, entry] : reference()[section].items()) {
      for (const auto& [frame, joints] : entry["frames"].items()) {
        cases.push_back({section, file, frame});
      }
    }
  }
  return cases;
}

class FkReference : public ::testing::TestWithParam<ReferenceCase> {};
TEST_P(FkReference, MatchesQuaternionFkInPython) {
  const ReferenceCase& c = GetParam();
  std::filesystem::path path;
  if (c.section == "files") {
    DUET_REQUIRE_DATA(c.file);
    path = test::data_dir() / c.file;
  } else {
    path = test::fixtures_dir() / c.file;
  }
  const double mm = reference()["mm_per_unit"].get<double>();
  const MotionClip clip = forward_kinematics(read_file(path, mm));
  const Eigen::Index frame = std::stol(c.frame);
  const auto& joints = reference()[c.section][c.file]["frames"][c.frame];
  ASSERT_FALSE(joints.empty());
  for (const auto& [name, xyz] : joints.items()) {
    SCOPED_TRACE(name);
    const Eigen::Index p = clip.index_of(name);
    ASSERT_GE(p, 0);
    const Eigen::Vector3d expected(xyz[0].get<double>(), xyz[1].get<double>(),
                                   xyz[2].get<double>());
    // Matrices here, quaternions there: both exact to double rounding over ≤ 12 chained
    // joints (~1e-12 relative); 1e-9 relative (1e-6 mm on a 1 m position) is far above that
    // and far below any convention error (a wrong order or sign moves joints by millimetres).
    const double tolerance = 1e-9 * std::max(1000.0, expected.norm());
    EXPECT_LT((clip.point(frame, p) - expected).norm(), tolerance);
  }
}
INSTANTIATE_TEST_SUITE_P(Cases, FkReference, ::testing::ValuesIn(reference_cases()),
                         [](const auto& param) {
                           std::string name = param.param.file + "_" + param.param.frame;
                           for (char& ch : name) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return name;
                         });

// ---- Properties on real motion -------------------------------------------------------------

// Rotations keep lengths: every joint without translation channels stays |offset|·mm from its
// parent in every frame.
TEST(FkProperties, BoneLengthsAreKeptInEveryFrame) {
  DUET_REQUIRE_DATA("cmu/22_14.bvh");
  const SkeletalMotion motion = read_file(test::data_dir() / "cmu/22_14.bvh", kCmuUnitMm);
  const MotionClip clip = forward_kinematics(motion);
  double worst = 0.0;
  for (std::size_t j = 1; j < motion.skeleton.joints.size(); ++j) {
    const Joint& joint = motion.skeleton.joints[j];
    const double length = joint.offset.norm() * kCmuUnitMm;
    for (Eigen::Index f = 0; f < clip.frames(); ++f) {
      const double got =
          (clip.point(f, static_cast<Eigen::Index>(j)) - clip.point(f, joint.parent)).norm();
      worst = std::max(worst, std::abs(got - length));
    }
  }
  EXPECT_LT(worst, 1e-9);  // mm; rounding of ~10 products of unit rotations on ~500 mm bones
}

// joint_transforms (one frame) and forward_kinematics (all frames) are two callers of one
// kernel; their results must agree in every frame.
TEST(FkProperties, JointTransformsAgreeWithForwardKinematics) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const SkeletalMotion motion = read_file(test::data_dir() / "cmu/18_01.bvh", kCmuUnitMm);
  const MotionClip clip = forward_kinematics(motion);
  for (Eigen::Index f : {Eigen::Index{0}, Eigen::Index{77}, clip.frames() - 1}) {
    const auto transforms = joint_transforms(motion, f);
    for (std::size_t j = 0; j < transforms.size(); ++j) {
      EXPECT_LT(
          (transforms[j].translation() * kCmuUnitMm - clip.point(f, static_cast<Eigen::Index>(j)))
              .norm(),
          1e-9);
    }
  }
}

}  // namespace
}  // namespace duet
