// Rendering benchmarks (issue #5): the tracker's hot path sample_points() against the
// straightforward baseline (render the whole silhouette mask, collect its pixels and its
// boundary), and the silhouette and shaded renderers, at 320×240 and 768×576.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "duet/render/body_renderer.hpp"
#include "duet/render/sample_points.hpp"

namespace {

using duet::BodyVertex;

// A standing adult 1.75 m tall facing +Z, arms slightly out (mm, Y up).
duet::BodyVertexMatrix standing_body() {
  duet::BodyVertexMatrix v;
  const auto set = [&](BodyVertex which, double x, double y, double z) {
    v.col(static_cast<int>(which)) << x, y, z;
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

// A camera 5 m in front of the body at 1 m height, focal length scaled with the width so the
// body covers the same share of the image at every size (~60 % of its height).
duet::Camera camera_of_width(int width) {
  duet::Camera camera;
  camera.width = width;
  camera.height = width * 3 / 4;
  const double f = 1.7 * width;
  camera.K << f, 0, width / 2.0, 0, f, camera.height / 2.0, 0, 0, 1;
  camera.R = Eigen::Vector3d(1, -1, -1).asDiagonal();
  camera.t = -camera.R * Eigen::Vector3d(0, 1000, 5000);
  return camera;
}

constexpr int kEdgePerSegment = 20;
constexpr int kInteriorPerSegment = 20;

void BM_SamplePoints(benchmark::State& state) {
  const duet::Camera camera = camera_of_width(static_cast<int>(state.range(0)));
  const auto vertices = standing_body();
  const auto size = duet::default_body_size();
  std::vector<duet::TruncatedCone> cones;
  duet::SampleWorkspace ws;
  for (auto _ : state) {
    duet::body_cones(vertices, size, cones);
    duet::sample_points(camera, cones, kEdgePerSegment, kInteriorPerSegment, ws);
    benchmark::DoNotOptimize(ws.edge.data());
    benchmark::DoNotOptimize(ws.interior.data());
  }
  state.counters["edge_points"] = static_cast<double>(ws.edge.size());
  state.counters["interior_points"] = static_cast<double>(ws.interior.size());
}
BENCHMARK(BM_SamplePoints)->Arg(320)->Arg(768);

// Baseline: render the mask, take every foreground pixel (region) and every boundary pixel
// (mask minus its erosion) as the points.
void BM_SamplePointsBaselineMask(benchmark::State& state) {
  const duet::Camera camera = camera_of_width(static_cast<int>(state.range(0)));
  const duet::BodyRenderer renderer(camera);
  const auto cones = duet::body_cones(standing_body(), duet::default_body_size());
  cv::Mat mask, eroded, boundary;
  std::vector<cv::Point> interior, edge;
  for (auto _ : state) {
    renderer.silhouette(cones, mask);
    cv::findNonZero(mask, interior);
    cv::erode(mask, eroded, cv::Mat());
    cv::subtract(mask, eroded, boundary);
    cv::findNonZero(boundary, edge);
    benchmark::DoNotOptimize(interior.data());
    benchmark::DoNotOptimize(edge.data());
  }
  state.counters["edge_points"] = static_cast<double>(edge.size());
  state.counters["interior_points"] = static_cast<double>(interior.size());
}
BENCHMARK(BM_SamplePointsBaselineMask)->Arg(320)->Arg(768);

void BM_RenderSilhouette(benchmark::State& state) {
  const duet::Camera camera = camera_of_width(static_cast<int>(state.range(0)));
  const duet::BodyRenderer renderer(camera);
  const auto cones = duet::body_cones(standing_body(), duet::default_body_size());
  cv::Mat mask;
  for (auto _ : state) {
    renderer.silhouette(cones, mask);
    benchmark::DoNotOptimize(mask.data);
  }
}
BENCHMARK(BM_RenderSilhouette)->Arg(320)->Arg(768);

void BM_RenderShaded(benchmark::State& state) {
  const duet::Camera camera = camera_of_width(static_cast<int>(state.range(0)));
  const duet::BodyRenderer renderer(camera);
  const auto cones = duet::body_cones(standing_body(), duet::default_body_size());
  const duet::ShadingOptions options;
  for (auto _ : state) {
    auto rendered = renderer.shade(cones, options);
    benchmark::DoNotOptimize(rendered.colour.data);
  }
}
BENCHMARK(BM_RenderShaded)->Arg(320)->Arg(768)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
