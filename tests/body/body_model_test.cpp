// Body model: the tables, the CMU skeletons' vertices measured against human proportions,
// weighted averages and the vertex error worked by hand, JSON round trips.
#include "duet/body/body_model.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "duet/io/bvh.hpp"
#include "duet/io/clip_preparation.hpp"
#include "duet/io/error.hpp"
#include "duet/io/hhi.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

double distance(const MotionClip& v, Eigen::Index f, BodyVertex a, BodyVertex b) {
  const auto name = [](BodyVertex x) {
    return std::string(body_vertex_names()[static_cast<std::size_t>(x)]);
  };
  return (v.point(f, v.index_of(name(a))) - v.point(f, v.index_of(name(b)))).norm();
}

TEST(BodyModel, TablesHaveTheSpecSizes) {
  std::set<std::string_view> vertices(body_vertex_names().begin(), body_vertex_names().end());
  EXPECT_EQ(vertices.size(), 20u);
  std::set<std::string_view> segments;
  for (const auto& s : body_segments()) {
    segments.insert(s.name);
    EXPECT_NE(s.from, s.to) << s.name;
  }
  EXPECT_EQ(segments.size(), 16u);
  EXPECT_EQ(body_segments().front().name, "head");
  EXPECT_EQ(body_segments().back().name, "right_foot");
  EXPECT_THROW(builtin_vertex_mapping("nope"), InvalidArgument);
}

class CmuBvh : public ::testing::TestWithParam<std::string> {};

TEST_P(CmuBvh, VerticesAreHumanSized) {
  DUET_REQUIRE_DATA("cmu/" + GetParam());
  std::vector<std::string> warnings;
  const MotionClip joints =
      forward_kinematics(read_bvh(test::data_dir() / "cmu" / GetParam(), {}, warnings));
  const auto mapping = find_vertex_mapping(joints.point_names);
  ASSERT_TRUE(mapping.has_value());
  EXPECT_EQ(mapping->name, "cmu-bvh");
  const MotionClip v = body_vertices(joints, *mapping);
  ASSERT_EQ(v.points(), 20);
  // Frame 0 is the T-pose: standing height from the toe tip to the head top, 1.5–1.9 m for
  // the adult subjects of these trials (README) — a sum of segment offsets, not stature.
  const auto y = [&](BodyVertex b) {
    return v.point(0, v.index_of(std::string(body_vertex_names()[static_cast<int>(b)]))).y();
  };
  const double height =
      y(BodyVertex::HeadTop) - std::min(y(BodyVertex::LeftToe), y(BodyVertex::RightToe));
  EXPECT_GT(height, 1500.0);
  EXPECT_LT(height, 1900.0);
  // Left and right limbs: the CMU skeletons are fitted per side; 5 % is the stated symmetry.
  using B = BodyVertex;
  const std::pair<std::pair<B, B>, std::pair<B, B>> limbs[] = {
      {{B::LeftShoulder, B::LeftElbow}, {B::RightShoulder, B::RightElbow}},
      {{B::LeftElbow, B::LeftWrist}, {B::RightElbow, B::RightWrist}},
      {{B::LeftHip, B::LeftKnee}, {B::RightHip, B::RightKnee}},
      {{B::LeftKnee, B::LeftAnkle}, {B::RightKnee, B::RightAnkle}}};
  for (Eigen::Index f : {Eigen::Index{0}, v.frames() / 2, v.frames() - 1}) {
    for (const auto& [l, r] : limbs) {
      const double left = distance(v, f, l.first, l.second);
      const double right = distance(v, f, r.first, r.second);
      EXPECT_NEAR(left / right, 1.0, 0.05) << GetParam() << " frame " << f;
      EXPECT_GT(left, 150.0);  // every long bone is longer than 15 cm
    }
  }
}
INSTANTIATE_TEST_SUITE_P(Files, CmuBvh,
                         ::testing::Values("18_01.bvh", "19_01.bvh", "22_14.bvh", "23_14.bvh"),
                         [](const auto& test_info) { return test_info.param.substr(0, 5); });

// A take laid out as the Bandai Namco Research Motion Dataset's BVH files are: the same 22
// joints and End Sites of zero offset, 6 channels on every joint whose position channels
// repeat the offsets (Hips' hold its translation; its OFFSET is unrelated, as in the files),
// centimetres. Here every rotation is zero and the offsets point the bones the way they go on
// a person standing upright (Y up) and facing +Z, walking 3 cm a frame along +Z, whose
// anatomical left (up × facing, right-handed) is +X: the _L joints sit at +X.
std::string bandai_layout_take() {
  struct J {
    const char* name;
    int depth;
    double x, y, z;
  };
  const std::vector<J> joints = {{"Hips", 1, 0.85, 93.98, -452.2}, {"Spine", 2, 0, 15.7, 0},
                                 {"Chest", 3, 0, 9.0, 0},          {"Neck", 4, 0, 16.4, 0},
                                 {"Head", 5, 0, 6.5, 0},           {"Shoulder_L", 4, 5.0, 13.0, 0},
                                 {"UpperArm_L", 5, 5.3, 0, 0},     {"LowerArm_L", 6, 0, -24.3, 0},
                                 {"Hand_L", 7, 0, -22.3, 0},       {"Shoulder_R", 4, -5.0, 13.0, 0},
                                 {"UpperArm_R", 5, -5.3, 0, 0},    {"LowerArm_R", 6, 0, -24.3, 0},
                                 {"Hand_R", 7, 0, -22.3, 0},       {"UpperLeg_L", 2, 6.5, -2.2, 0},
                                 {"LowerLeg_L", 3, 0, -39.1, 0},   {"Foot_L", 4, 0, -41.0, 0},
                                 {"Toes_L", 5, 0, -7.5, 9.0},      {"UpperLeg_R", 2, -6.5, -2.2, 0},
                                 {"LowerLeg_R", 3, 0, -39.1, 0},   {"Foot_R", 4, 0, -41.0, 0},
                                 {"Toes_R", 5, 0, -7.5, 9.0}};
  const char* channels = "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation";
  std::ostringstream out;
  out << "HIERARCHY\nROOT joint_Root\n{\n  OFFSET 0 0 0\n  " << channels << "\n";
  const auto indent = [](int depth) {
    return std::string(2 * static_cast<std::size_t>(depth), ' ');
  };
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const J& joint = joints[j];
    out << indent(joint.depth) << "JOINT " << joint.name << "\n"
        << indent(joint.depth) << "{\n"
        << indent(joint.depth + 1) << fmt::format("OFFSET {} {} {}\n", joint.x, joint.y, joint.z)
        << indent(joint.depth + 1) << channels << "\n";
    const int next = j + 1 < joints.size() ? joints[j + 1].depth : 1;
    if (next <= joint.depth) {  // a leaf: its End Site, then close up to the next joint's level
      out << indent(joint.depth + 1) << "End Site\n"
          << indent(joint.depth + 1) << "{\n"
          << indent(joint.depth + 2) << "OFFSET 0 0 0\n"
          << indent(joint.depth + 1) << "}\n";
      for (int d = joint.depth; d >= next; --d) out << indent(d) << "}\n";
    }
  }
  out << "}\nMOTION\nFrames: 3\nFrame Time: 0.0333333\n";
  for (int f = 0; f < 3; ++f) {
    out << "0 0 0 0 0 0";
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const J& joint = joints[j];
      if (j == 0) {
        out << fmt::format(" 0 93.5 {} 0 0 0", 3.0 * f);
      } else {
        out << fmt::format(" {} {} {} 0 0 0", joint.x, joint.y, joint.z);
      }
    }
    out << "\n";
  }
  return out.str();
}

double vertex_y(const MotionClip& v, Eigen::Index f, BodyVertex b) {
  return v.point(f, v.index_of(std::string(body_vertex_names()[static_cast<int>(b)]))).y();
}

Eigen::Vector3d vertex_at(const MotionClip& v, Eigen::Index f, BodyVertex b) {
  return v.point(f, v.index_of(std::string(body_vertex_names()[static_cast<int>(b)])));
}

TEST(BodyModel, BandaiLayoutTakeReadsWithoutFlagsAndMapsToAHumanBody) {
  std::vector<std::string> warnings;
  const SkeletalMotion motion = parse_bvh(bandai_layout_take(), "bandai.bvh", {}, warnings);
  EXPECT_DOUBLE_EQ(motion.mm_per_unit, 10.0);  // centimetres, guessed
  const MotionClip joints = forward_kinematics(motion);
  const auto mapping = find_vertex_mapping(joints.point_names);
  ASSERT_TRUE(mapping.has_value());
  EXPECT_EQ(mapping->name, "bandai-bvh");
  const MotionClip v = body_vertices(joints, *mapping);
  ASSERT_EQ(v.points(), 20);
  using B = BodyVertex;
  // Offsets summed by hand (cm): Hips at 93.5; Head 93.5 + 15.7 + 9.0 + 16.4 + 6.5 = 141.1,
  // Neck 134.6, so head_top = 3 · 141.1 − 2 · 134.6 = 154.1; Toes 93.5 − 2.2 − 39.1 − 41.0 −
  // 7.5 = 3.7, Foot 11.2, so toe = 1.4 · 3.7 − 0.4 · 11.2 = 0.7: 1534 mm tall.
  EXPECT_NEAR(vertex_y(v, 0, B::HeadTop), 1541.0, 1e-6);
  EXPECT_NEAR(vertex_y(v, 0, B::LeftToe), 7.0, 1e-6);
  const double stature = vertex_y(v, 0, B::HeadTop) - vertex_y(v, 0, B::LeftToe);
  EXPECT_GT(stature, 1500.0);
  EXPECT_LT(stature, 2000.0);
  // The pelvis halfway from Hips (935) to Spine (1092), not at Hips' OFFSET added to it.
  EXPECT_NEAR(vertex_y(v, 0, B::Pelvis), 1013.5, 1e-6);
  EXPECT_NEAR(vertex_at(v, 2, B::Pelvis).z() - vertex_at(v, 0, B::Pelvis).z(), 60.0, 1e-6);
  // Left is +X for this facing (the walk goes along +Z); the hand 30 % of the forearm past
  // the wrist: 1.3 · (935 + 157 + 90 + 130 − 243 − 223) − 0.3 · (935 + 157 + 90 + 130 − 243).
  EXPECT_GT(vertex_at(v, 0, B::LeftHand).x(), 0.0);
  EXPECT_LT(vertex_at(v, 0, B::RightHand).x(), 0.0);
  EXPECT_GT(vertex_at(v, 0, B::LeftHip).x(), 0.0);
  EXPECT_NEAR(vertex_y(v, 0, B::LeftHand), 1.3 * 846.0 - 0.3 * 1069.0, 1e-6);
  // Frame 0 stands with the arms down: not an added rest pose, nothing to drop.
  EXPECT_FALSE(examine_first_frame(joints).is_rest_pose);
}

// The real takes: the side the names say is the side the walking direction says. The facing
// is where the pelvis goes (the take walks forward), left = up × facing; the CMU walk is
// checked the same way, so both mappings put the left hand on the same side of the body.
class WalkSides : public ::testing::TestWithParam<std::string> {};

TEST_P(WalkSides, LeftVerticesLieLeftOfTheWalkingDirection) {
  DUET_REQUIRE_DATA(GetParam());
  std::vector<std::string> warnings;
  const SkeletalMotion motion = read_bvh(test::data_dir() / GetParam(), {}, warnings);
  const MotionClip joints = forward_kinematics(motion);
  const auto mapping = find_vertex_mapping(joints.point_names);
  ASSERT_TRUE(mapping.has_value());
  const MotionClip v = body_vertices(joints, *mapping);
  using B = BodyVertex;
  const Eigen::Index last = v.frames() - 1;
  Eigen::Vector3d facing = vertex_at(v, last, B::Pelvis) - vertex_at(v, 1, B::Pelvis);
  facing.y() = 0.0;
  ASSERT_GT(facing.norm(), 1000.0) << "a walk of at least a metre";
  const Eigen::Vector3d left = Eigen::Vector3d::UnitY().cross(facing.normalized());
  double hand = 0.0;
  double hip = 0.0;
  for (Eigen::Index f = 1; f <= last; ++f) {
    hand += (vertex_at(v, f, B::LeftHand) - vertex_at(v, f, B::RightHand)).dot(left);
    hip += (vertex_at(v, f, B::LeftHip) - vertex_at(v, f, B::RightHip)).dot(left);
    // Y up throughout: head above pelvis above both ankles.
    ASSERT_GT(vertex_y(v, f, B::HeadTop), vertex_y(v, f, B::Pelvis)) << f;
    ASSERT_GT(vertex_y(v, f, B::Pelvis), vertex_y(v, f, B::LeftAnkle)) << f;
    ASSERT_GT(vertex_y(v, f, B::Pelvis), vertex_y(v, f, B::RightAnkle)) << f;
  }
  EXPECT_GT(hand / static_cast<double>(last), 150.0) << "hands ≥ 15 cm apart, left on the left";
  EXPECT_GT(hip / static_cast<double>(last), 100.0) << "hip joints ≥ 10 cm apart";
  const double stature = vertex_y(v, 1, B::HeadTop) -
                         std::min(vertex_y(v, 1, B::LeftToe), vertex_y(v, 1, B::RightToe));
  EXPECT_GT(stature, 1450.0);  // walking, so a little below the standing height
  EXPECT_LT(stature, 2000.0);
}
INSTANTIATE_TEST_SUITE_P(Files, WalkSides,
                         ::testing::Values("cmu/20_04.bvh",
                                           "bandai/dataset-1/dataset-1_walk_normal_001.bvh",
                                           "bandai/dataset-2/dataset-2_walk_normal_001.bvh"),
                         [](const auto& test_info) {
                           const std::string& file = test_info.param;
                           if (file.rfind("cmu/", 0) == 0) return std::string("cmu");
                           return file.find("dataset-1") != std::string::npos
                                      ? std::string("bandai1")
                                      : std::string("bandai2");
                         });

TEST(BodyModel, BandaiStandingTakeIsHumanSized) {
  const std::string take = "bandai/dataset-1/dataset-1_bow_normal_001.bvh";
  DUET_REQUIRE_DATA(take);
  std::vector<std::string> warnings;
  const SkeletalMotion motion = read_bvh(test::data_dir() / take, {}, warnings);
  EXPECT_DOUBLE_EQ(motion.mm_per_unit, 10.0);
  const MotionClip joints = forward_kinematics(motion);
  EXPECT_FALSE(examine_first_frame(joints).is_rest_pose);
  const MotionClip v = body_vertices(joints, builtin_vertex_mapping("bandai-bvh"));
  using B = BodyVertex;
  // Frame 0 stands before the bow.
  const double stature = vertex_y(v, 0, B::HeadTop) -
                         std::min(vertex_y(v, 0, B::LeftToe), vertex_y(v, 0, B::RightToe));
  EXPECT_GT(stature, 1500.0);
  EXPECT_LT(stature, 2000.0);
  // Every file has the same bones (README): thigh 39.08 cm, shin 40.99 cm, both sides.
  EXPECT_NEAR(distance(v, 0, B::LeftHip, B::LeftKnee), 390.8, 0.5);
  EXPECT_NEAR(distance(v, 0, B::RightKnee, B::RightAnkle), 409.9, 0.5);
}

TEST(BodyModel, WeightedAverageAndMissingSource) {
  MotionClip clip;
  clip.point_names = {"Spine", "Spine1", "Hips"};
  clip.positions_mm.resize(1, 9);
  clip.positions_mm << 0, 100, 0, 10, 300, 20, 0, 0, 0;
  VertexMapping m;
  m.name = "test";
  m.sources[static_cast<int>(BodyVertex::Chest)] = {{"Spine", 0.5}, {"Spine1", 0.5}};
  m.sources[static_cast<int>(BodyVertex::Pelvis)] = {{"Hips", 1.0}};
  const MotionClip v = body_vertices(clip, m);
  EXPECT_EQ(v.point_names, (std::vector<std::string>{"chest", "pelvis"}));
  EXPECT_EQ(v.point(0, 0), Eigen::Vector3d(5, 200, 10));
  m.sources[static_cast<int>(BodyVertex::Neck)] = {{"Neck1", 1.0}};
  EXPECT_THROW(body_vertices(clip, m), InvalidArgument);
}

TEST(BodyModel, HhiMapsToTheUpperBody) {
  const auto mapping = find_vertex_mapping(hhi::joint_names());
  ASSERT_TRUE(mapping.has_value());
  EXPECT_EQ(mapping->name, "hhi");
  EXPECT_TRUE(mapping->has(BodyVertex::Chest));
  EXPECT_TRUE(mapping->has(BodyVertex::LeftWrist));
  EXPECT_FALSE(mapping->has(BodyVertex::Pelvis));
  EXPECT_FALSE(mapping->has(BodyVertex::LeftKnee));
}

TEST(BodyModel, PartialVertexClipMapsToItself) {
  const auto mapping = find_vertex_mapping({"head_top", "neck", "left_hand"});
  ASSERT_TRUE(mapping.has_value());
  EXPECT_EQ(mapping->name, "vertices");
  EXPECT_TRUE(mapping->has(BodyVertex::LeftHand));
  EXPECT_FALSE(mapping->has(BodyVertex::Chest));
  EXPECT_FALSE(find_vertex_mapping({"a", "b"}).has_value());
}

TEST(BodyModel, MeanVertexErrorByHand) {
  MotionClip truth;
  truth.point_names = {"neck", "chest", "pelvis"};
  truth.positions_mm = Eigen::MatrixXd::Zero(2, 9);
  MotionClip estimate;
  estimate.point_names = {"chest", "neck", "left_hand"};  // other order; left_hand not in truth
  estimate.positions_mm = Eigen::MatrixXd::Zero(2, 9);
  estimate.positions_mm.row(0).head<3>() << 3, 4, 0;      // chest off by 5
  estimate.positions_mm.row(1).segment<3>(3) << 0, 0, 2;  // neck off by 2
  estimate.positions_mm.row(1).tail<3>() << 99, 99, 99;   // ignored
  const Eigen::VectorXd e = mean_vertex_error_mm(estimate, truth);
  ASSERT_EQ(e.size(), 2);
  EXPECT_DOUBLE_EQ(e[0], 2.5);  // (5 + 0) / 2
  EXPECT_DOUBLE_EQ(e[1], 1.0);  // (0 + 2) / 2
  truth.positions_mm.conservativeResize(3, Eigen::NoChange);
  EXPECT_THROW(mean_vertex_error_mm(estimate, truth), DimensionError);
}

TEST(BodyModel, SizeScalesWithHeightAndRoundTrips) {
  const BodySize adult = default_body_size();
  const BodySize child = default_body_size(1400.0);
  for (int s = 0; s < kBodySegmentCount; ++s) {
    EXPECT_GT(adult.radii_mm[s].first, 20.0);
    EXPECT_LT(adult.radii_mm[s].first, 200.0);
    EXPECT_DOUBLE_EQ(child.radii_mm[s].first, adult.radii_mm[s].first * 0.8);
    EXPECT_DOUBLE_EQ(child.radii_mm[s].second, adult.radii_mm[s].second * 0.8);
  }
  EXPECT_THROW(default_body_size(-1.0), InvalidArgument);
  test::TempDir dir;
  write_body_size(dir / "size.json", child);
  const BodySize back = read_body_size(dir / "size.json");
  EXPECT_EQ(back.height_mm, 1400.0);
  EXPECT_EQ(back.radii_mm, child.radii_mm);
  test::write_text(dir / "bad.json", R"({"height_mm": 1700, "segments": {"tail": [1, 2]}})");
  EXPECT_THROW(read_body_size(dir / "bad.json"), ParseError);
  test::write_text(dir / "broken.json", R"({"height_mm": )");
  EXPECT_THROW(read_body_size(dir / "broken.json"), ParseError);
}

TEST(BodyModel, MappingFileRoundTrips) {
  test::TempDir dir;
  for (const char* name : {"cmu-bvh", "cmu-asf", "bandai-bvh", "hhi", "vertices"}) {
    const VertexMapping m = builtin_vertex_mapping(name);
    write_vertex_mapping(dir / "m.json", m);
    const VertexMapping back = read_vertex_mapping(dir / "m.json");
    EXPECT_EQ(back.name, name);
    for (int v = 0; v < kBodyVertexCount; ++v) {
      auto a = m.sources[v];
      auto b = back.sources[v];
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      EXPECT_EQ(a, b) << name << " vertex " << v;
    }
  }
  test::write_text(dir / "w.json", R"({"vertices": {"neck": {"a": 0.5, "b": 0.4}}})");
  EXPECT_THROW(read_vertex_mapping(dir / "w.json"), ParseError);
  test::write_text(dir / "v.json", R"({"vertices": {"tail": {"a": 1}}})");
  EXPECT_THROW(read_vertex_mapping(dir / "v.json"), ParseError);
}

}  // namespace
}  // namespace duet
