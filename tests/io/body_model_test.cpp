// Body model: the tables, the CMU skeletons' vertices measured against human proportions,
// weighted averages and the vertex error worked by hand, JSON round trips.
#include "duet/io/body_model.hpp"

#include <gtest/gtest.h>

#include <set>

#include "duet/io/bvh.hpp"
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
  for (const char* name : {"cmu-bvh", "cmu-asf", "hhi", "vertices"}) {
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
