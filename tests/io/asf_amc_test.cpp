// ASF/AMC reader: skeleton structure, units, FK positions worked out by hand on the fixture
// tests/data/asf/07.asf + 07_01.amc (axis-aligned bones, so positions are sums of direction ×
// length and one or two 90° rotations), and the skeleton lookup.
#include "duet/io/asf_amc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "duet/io/error.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

constexpr double kUnitMm = 25.4 / 0.45;  // the fixture's ":units length 0.45"

SkeletalMotion read_fixture() {
  std::vector<std::string> warnings;
  return read_amc(test::fixtures_dir() / "asf" / "07_01.amc", ReadOptions{}, warnings);
}

TEST(AsfTest, SkeletonStructureMatchesTheFile) {
  std::vector<std::string> warnings;
  double mm_per_unit = 0.0;
  const Skeleton s = read_asf(test::fixtures_dir() / "asf" / "07.asf", {}, warnings, &mm_per_unit);
  // Exact: 25.4 / 0.45 computed the same way on both sides.
  EXPECT_DOUBLE_EQ(mm_per_unit, kUnitMm);
  const std::vector<std::string> names = {"root",          "lhipjoint", "lfemur",       "ltibia",
                                          "ltibia_End",    "lowerback", "upperback",    "lclavicle",
                                          "lclavicle_End", "rclavicle", "rclavicle_End"};
  const std::vector<int> parents = {-1, 0, 1, 2, 3, 0, 5, 6, 7, 6, 9};
  ASSERT_EQ(s.joints.size(), names.size());
  for (std::size_t j = 0; j < names.size(); ++j) {
    EXPECT_EQ(s.joints[j].name, names[j]);
    EXPECT_EQ(s.joints[j].parent, parents[j]) << names[j];
  }
  // A child's offset is its parent bone's direction × length (file values, exact).
  EXPECT_EQ(s.joints[2].offset, Eigen::Vector3d(1.5, 0, 0));   // lfemur: lhipjoint's end
  EXPECT_EQ(s.joints[4].offset, Eigen::Vector3d(0, -7.5, 0));  // ltibia_End
  EXPECT_EQ(s.joints[9].offset, Eigen::Vector3d(0, 2.5, 0));   // rclavicle: upperback's end
  EXPECT_EQ(s.joints[10].offset, Eigen::Vector3d(-3, 0, 0));
  EXPECT_TRUE(s.joints[4].end_site);
  using C = Channel;
  EXPECT_EQ(s.joints[0].channels, (std::vector<C>{C::Xposition, C::Yposition, C::Zposition,
                                                  C::Zrotation, C::Yrotation, C::Xrotation}));
  EXPECT_TRUE(s.joints[1].channels.empty());  // lhipjoint has no dof
  EXPECT_EQ(s.joints[3].channels, (std::vector<C>{C::Xrotation}));
  EXPECT_EQ(s.joints[7].channels, (std::vector<C>{C::Zrotation, C::Yrotation}));
  // ltibia's "axis 0 0 20 XYZ" is a 20° turn about Z; 1e-15: rounding of cos/sin.
  const double a = 20.0 * std::numbers::pi / 180.0;
  Eigen::Matrix3d rz;
  rz << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  EXPECT_TRUE(s.joints[3].axis.isApprox(rz, 1e-15));
}

TEST(AmcTest, ValuesGoToTheSharedChannelOrder) {
  const SkeletalMotion m = read_fixture();
  EXPECT_EQ(m.fps, kAmcDefaultFps);
  EXPECT_DOUBLE_EQ(m.mm_per_unit, kUnitMm);
  ASSERT_EQ(m.channel_values.rows(), 3);
  ASSERT_EQ(m.channel_values.cols(), 20);  // 6 + 3 + 1 + 3 + 3 + 2 + 2
  // root "1 2 3 0 90 0" (TX TY TZ RX RY RZ) → Xp Yp Zp Zr Yr Xr = 1 2 3 0 90 0.
  EXPECT_EQ(m.channel_values.row(2).head<6>(),
            (Eigen::Matrix<double, 1, 6>() << 1, 2, 3, 0, 90, 0).finished());
  // lowerback "90 90 0" (rx ry rz) → Zr Yr Xr = 0 90 90; columns: root 6, lfemur 3, ltibia 1.
  EXPECT_EQ(m.channel_values.row(1).segment<3>(10), Eigen::RowVector3d(0, 90, 90));
  EXPECT_EQ(m.channel_values(1, 9), 90.0);  // ltibia rx
}

/// Positions of the fixture's joints (in ASF units) at each frame, worked out by hand.
struct FkCase {
  int frame;
  std::string joint;
  Eigen::Vector3d expected_units;
};

class AmcFkTest : public ::testing::TestWithParam<FkCase> {};

TEST_P(AmcFkTest, JointPositionsMatchHandComputation) {
  const SkeletalMotion m = read_fixture();
  const MotionClip clip = forward_kinematics(m);
  const auto p = clip.index_of(GetParam().joint);
  ASSERT_GE(p, 0) << GetParam().joint;
  // Relative 1e-12: a few double roundings in rotations built from degrees.
  EXPECT_TRUE(clip.point(GetParam().frame, p).isApprox(GetParam().expected_units * kUnitMm, 1e-12))
      << GetParam().joint << " frame " << GetParam().frame << ": "
      << clip.point(GetParam().frame, p).transpose() / kUnitMm;
}

// Frame 0 (file frame 1): all angles 0, root at (1, 2, 3): sums of direction × length.
// Frame 1: ltibia rx = 90 about its axis Rz(20)·x = (c, s, 0): the shin (0, −1, 0) turns to
//   (0,0,−c) + (c,s,0)(−s) = (−cs, −s², −c) (Rodrigues, θ = 90°); lowerback rx = ry = 90:
//   M = Ry(90)·Rx(90) takes y → z → x, so the spine points along +x.
// Frame 2: root ry = 90 (x → −z).
const double kC = std::cos(20.0 * std::numbers::pi / 180.0);
const double kS = std::sin(20.0 * std::numbers::pi / 180.0);
INSTANTIATE_TEST_SUITE_P(
    Fixture, AmcFkTest,
    ::testing::Values(FkCase{0, "root", {1, 2, 3}}, FkCase{0, "lfemur", {2.5, 2, 3}},
                      FkCase{0, "ltibia", {2.5, -5, 3}}, FkCase{0, "ltibia_End", {2.5, -12.5, 3}},
                      FkCase{0, "upperback", {1, 4, 3}}, FkCase{0, "lclavicle_End", {4, 6.5, 3}},
                      FkCase{0, "rclavicle_End", {-2, 6.5, 3}},
                      FkCase{
                          1, "ltibia_End", {2.5 - 7.5 * kC * kS, -5 - 7.5 * kS* kS, 3 - 7.5 * kC}},
                      FkCase{1, "upperback", {3, 2, 3}}, FkCase{1, "lclavicle", {5.5, 2, 3}},
                      FkCase{1, "lclavicle_End", {5.5, 2, 0}},
                      FkCase{1, "rclavicle_End", {5.5, 2, 6}}, FkCase{2, "lfemur", {1, 2, 1.5}},
                      FkCase{2, "ltibia_End", {1, -12.5, 1.5}},
                      FkCase{2, "lclavicle_End", {1, 6.5, 0}}));

const char* kSmallAsf = R"(:version 1.10
:units
  angle deg
:root
  order TX TY TZ RX RY RZ
  axis XYZ
  position 0 0 0
  orientation 0 0 0
:bonedata
  begin
    id 1
    name a
    direction 0 1 0
    length 2
    axis 0 0 0 XYZ
    dof rx
  end
:hierarchy
  begin
    root a
  end
)";

TEST(AsfTest, UnitFromOptionsOnlyWhenTheFileHasNone) {
  std::vector<std::string> warnings;
  double mm = 0.0;
  ReadOptions options;
  options.mm_per_unit = 10.0;
  parse_asf(kSmallAsf, "small.asf", options, warnings, &mm);
  EXPECT_EQ(mm, 10.0);
  parse_asf(kSmallAsf, "small.asf", {}, warnings, &mm);
  EXPECT_EQ(mm, 25.4);  // Acclaim's default: inches
  ASSERT_FALSE(warnings.empty());
  std::vector<std::string> w2;
  parse_asf(
      std::string(kSmallAsf).replace(std::string(kSmallAsf).find("angle"), 0, "length 0.5\n  "),
      "small.asf", options, w2, &mm);
  EXPECT_EQ(mm, 25.4 / 0.5);  // the file's unit wins over the option
}

TEST(AmcTest, AbsentBoneIsRestPoseWithWarningOrStrictErrorWhenFullySpecified) {
  std::vector<std::string> warnings;
  const Skeleton s = parse_asf(kSmallAsf, "small.asf", {}, warnings, nullptr);
  const std::string amc =
      ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\na 30\n2\nroot 1 0 0 0 0 0\n";
  try {
    parse_amc(amc, "small.amc", s, 1.0, {}, warnings);
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_TRUE(e.lenient_could_read());
    EXPECT_EQ(e.where().line, 6);  // the frame-number line of frame 2
  }
  ReadOptions lenient;
  lenient.lenient = true;
  warnings.clear();
  const SkeletalMotion m = parse_amc(amc, "small.amc", s, 1.0, lenient, warnings);
  EXPECT_EQ(m.channel_values(1, 6), 0.0);
  EXPECT_EQ(m.channel_values(0, 6), 30.0);
  // Without :FULLY-SPECIFIED an absent bone is allowed even in strict mode.
  const SkeletalMotion m2 = parse_amc(amc.substr(17), "small.amc", s, 1.0, {}, warnings);
  EXPECT_EQ(m2.channel_values.rows(), 2);
}

TEST(AmcTest, RadiansAreStoredAsDegrees) {
  std::vector<std::string> warnings;
  const Skeleton s = parse_asf(kSmallAsf, "small.asf", {}, warnings, nullptr);
  const SkeletalMotion m = parse_amc(":RADIANS\n1\nroot 5 0 0 0 0 0\na 1.5707963267948966\n",
                                     "r.amc", s, 1.0, {}, warnings);
  EXPECT_NEAR(m.channel_values(0, 6), 90.0, 1e-12);  // π/2 printed to 17 digits
  EXPECT_EQ(m.channel_values(0, 0), 5.0);            // translations are not angles
}

TEST(AmcTest, DefaultSkeletonIsTheSubjectsAsfBeside) {
  EXPECT_EQ(default_asf_for("/d/01_01.amc"), std::filesystem::path("/d/01.asf"));
  EXPECT_EQ(default_asf_for("/d/walk.amc"), std::filesystem::path("/d/walk.asf"));
}

TEST(AmcTest, MissingSkeletonNamesBothPaths) {
  test::TempDir dir;
  test::write_text(dir / "12_03.amc", "1\nroot 0 0 0 0 0 0\n");
  std::vector<std::string> warnings;
  try {
    read_amc(dir / "12_03.amc", {}, warnings);
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dir / "12_03.amc").string()), std::string::npos) << what;
    EXPECT_NE(what.find((dir / "12.asf").string()), std::string::npos) << what;
    EXPECT_NE(what.find("--skeleton"), std::string::npos) << what;
  }
  ReadOptions options;
  options.skeleton = test::fixtures_dir() / "asf" / "07.asf";
  test::write_text(dir / "12_04.amc", "1\nroot 0 0 0 0 0 0\n");
  EXPECT_EQ(read_amc(dir / "12_04.amc", options, warnings).channel_values.rows(), 1);
}

}  // namespace
}  // namespace duet
