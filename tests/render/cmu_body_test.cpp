// A whole body from real mocap (CMU 18_01) rendered through a simple synthetic camera: the
// silhouette's vertical extent must agree with the projected head-top and foot vertices.
#include <gtest/gtest.h>

#include <limits>
#include <opencv2/core.hpp>

#include "duet/body/body_model.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/motion_file.hpp"
#include "duet/render/body_renderer.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

// 640×480, f = 800 px, centre at 5 m on +Z at 0.9 m height looking back along −Z with image y
// down: R = diag(1, −1, −1), t = −R·C.
Camera front_camera() {
  Camera camera;
  camera.width = 640;
  camera.height = 480;
  camera.K << 800, 0, 320, 0, 800, 240, 0, 0, 1;
  camera.R = Eigen::Vector3d(1, -1, -1).asDiagonal();
  camera.t = -camera.R * Eigen::Vector3d(0, 900, 5000);
  return camera;
}

class CmuBody : public testing::TestWithParam<bool> {};

TEST_P(CmuBody, SilhouetteSpansTheProjectedVertices) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const bool exact = GetParam();
  ReadOptions options;
  options.mm_per_unit = kCmuUnitMm;
  const MotionClip clip = read_motion(test::data_dir() / "cmu/18_01.bvh", options).clip;
  const auto mapping = find_vertex_mapping(clip.point_names);
  ASSERT_TRUE(mapping.has_value());
  MotionClip vertices = body_vertices(slice_frames(clip, 1, 40), *mapping);  // frame 0: T-pose
  vertices = transformed(vertices, normalising_transform(vertices));
  const Camera camera = front_camera();
  const BodyRenderer renderer(camera);
  const BodySize size = default_body_size(1750.0);
  for (const Eigen::Index frame : {0, 20, 39}) {
    const BodyVertexMatrix v = body_vertex_matrix(vertices, frame);
    const auto cones = body_cones(v, size);
    ASSERT_EQ(cones.size(), static_cast<std::size_t>(kBodySegmentCount));
    const cv::Mat mask = exact ? renderer.cast(cones).mask : renderer.silhouette(cones);
    cv::Mat rows;
    cv::reduce(mask, rows, 1, cv::REDUCE_MAX);
    int top = -1, bottom = -1;
    for (int r = 0; r < rows.rows; ++r)
      if (rows.at<unsigned char>(r) > 0) {
        if (top < 0) top = r;
        bottom = r;
      }
    ASSERT_GE(top, 0);
    // Bounds from the vertices: every vertex is on a cone axis, so inside the silhouette; the
    // silhouette reaches at most a cone radius (in px at that depth) beyond any vertex.
    double v_min = std::numeric_limits<double>::infinity(), v_max = -v_min;
    double reach_min = v_min, reach_max = -v_min;
    double largest_radius_mm = 0.0;
    for (const auto& [ra, rb] : size.radii_mm)
      largest_radius_mm = std::max({largest_radius_mm, ra, rb});
    for (int i = 0; i < kBodyVertexCount; ++i) {
      const Eigen::Vector2d p = camera.project(v.col(i));
      const double r_px = largest_radius_mm * 800.0 / camera.depth(v.col(i));
      v_min = std::min(v_min, p.y());
      v_max = std::max(v_max, p.y());
      reach_min = std::min(reach_min, p.y() - r_px);
      reach_max = std::max(reach_max, p.y() + r_px);
    }
    // 1 px: rasterisation of the outline.
    EXPECT_LE(top, v_min + 1) << "frame " << frame;
    EXPECT_GE(bottom, v_max - 1) << "frame " << frame;
    EXPECT_GE(top, reach_min - 1) << "frame " << frame;
    EXPECT_LE(bottom, reach_max + 1) << "frame " << frame;
    // Plausible: a 1.6–1.9 m person about 5 m away, f = 800 px: 250–310 px tall.
    EXPECT_GT(bottom - top, 240) << "frame " << frame;
    EXPECT_LT(bottom - top, 330) << "frame " << frame;
  }
}

INSTANTIATE_TEST_SUITE_P(Renderers, CmuBody, testing::Bool(),
                         [](const testing::TestParamInfo<bool>& param) {
                           return param.param ? "RayCast" : "Outline";
                         });

}  // namespace
}  // namespace duet
