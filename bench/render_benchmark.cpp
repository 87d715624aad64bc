// Rendering benchmarks: the tracker's hot path sample_points() against the
// straightforward baseline (render the whole silhouette mask, collect its pixels and its
// boundary), the silhouette and shaded renderers at 320×240 and 768×576, and one composite
// frame against whole-image OpenCV operations.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "duet/render/body_renderer.hpp"
#include "duet/render/compositor.hpp"
#include "duet/render/sample_points.hpp"

namespace {

using duet::BodyVertex;

// A standing adult 1.75 m tall facing +Z at (x, 0, z), arms slightly out (mm, Y up).
duet::BodyVertexMatrix standing_body(double x = 0.0, double z = 0.0) {
  duet::BodyVertexMatrix v;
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

// Compositing (docs/render.md §Compositing): one composite frame — shadow, shaded character,
// occlusion by a nearer tracked person with a silhouette — at 320×240 and 640×480, reusing one
// CompositeLayers as the live loop does, against the 33 ms frame budget; and the straightforward
// baseline in the same binary: a fresh shade() of the character, a fresh cast() of the person
// and a whole-image shadow blur, done with OpenCV whole-image operations.
struct Scene {
  duet::Camera camera;
  cv::Mat frame;
  cv::Mat silhouette;
  std::vector<duet::TruncatedCone> character;
  std::vector<duet::TruncatedCone> person;
};

Scene make_scene(int width) {
  // One thread, as the live loop's budget is one core (docs/pipeline.md); OpenCV's own thread pool
  // would otherwise spread the whole-image operations over every core.
  cv::setNumThreads(1);
  Scene s;
  s.camera = camera_of_width(width);
  s.frame = cv::Mat(s.camera.height, s.camera.width, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(s.frame, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
  const auto size = duet::default_body_size();
  s.character = duet::body_cones(standing_body(-200, 0), size);
  s.person = duet::body_cones(standing_body(250, 1200), size);
  s.silhouette = duet::BodyRenderer(s.camera).cast(s.person).mask;
  return s;
}

duet::CompositorOptions bench_options() {
  duet::CompositorOptions options;
  options.shading.light_direction = Eigen::Vector3d(0.3, 1.0, -0.5);
  options.shadow_opacity = 0.45;
  options.shadow_softness_px = 3.0;
  return options;
}

void BM_CompositeFrame(benchmark::State& state) {
  const Scene s = make_scene(static_cast<int>(state.range(0)));
  const duet::Compositor compositor(s.camera, bench_options());
  duet::CompositeLayers layers;
  for (auto _ : state) {
    compositor.composite(s.frame, s.character, s.person, s.silhouette, layers);
    benchmark::DoNotOptimize(layers.image.data);
  }
  state.counters["occluded_px"] = cv::countNonZero(layers.occluded);
  state.counters["character_px"] = cv::countNonZero(layers.character_mask);
  state.SetLabel(std::to_string(s.camera.width) + "x" + std::to_string(s.camera.height));
}
BENCHMARK(BM_CompositeFrame)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);

// The character alone (no person, no shadow): the cost of BodyRenderer::shade inside it.
void BM_CompositeCharacterOnly(benchmark::State& state) {
  const Scene s = make_scene(static_cast<int>(state.range(0)));
  duet::CompositorOptions options = bench_options();
  options.shadow_opacity = 0.0;
  const duet::Compositor compositor(s.camera, options);
  duet::CompositeLayers layers;
  for (auto _ : state) {
    compositor.composite(s.frame, s.character, {}, cv::Mat(), layers);
    benchmark::DoNotOptimize(layers.image.data);
  }
}
BENCHMARK(BM_CompositeCharacterOnly)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);

// Baseline: the same composite written as whole-image OpenCV operations with fresh buffers —
// shadow drawn and blurred over the whole frame, the frame darkened by a float multiply, the
// character shaded, the occlusion mask by cv::compare / bitwise_and and a masked copy.
void BM_CompositeBaseline(benchmark::State& state) {
  const Scene s = make_scene(static_cast<int>(state.range(0)));
  const duet::Compositor compositor(s.camera, bench_options());
  const duet::BodyRenderer renderer(s.camera);
  for (auto _ : state) {
    cv::Mat footprint;
    compositor.shadow_footprint(s.character, footprint);
    cv::GaussianBlur(footprint, footprint, cv::Size(0, 0), 3.0);
    footprint.setTo(0, s.silhouette);
    cv::Mat keep;
    footprint.convertTo(keep, CV_32F, -0.45 / 255.0, 1.0);
    cv::Mat keep3, frame_float, darkened;
    cv::cvtColor(keep, keep3, cv::COLOR_GRAY2BGR);
    s.frame.convertTo(frame_float, CV_32FC3);
    cv::multiply(frame_float, keep3, frame_float);
    frame_float.convertTo(darkened, CV_8UC3);
    const duet::RenderedBody character =
        renderer.shade(s.character, bench_options().shading, darkened);
    const duet::RenderedBody person = renderer.cast(s.person);
    cv::Mat nearer, occluded;
    cv::compare(person.depth, character.depth, nearer, cv::CMP_LT);
    cv::bitwise_and(nearer, s.silhouette, occluded);
    cv::bitwise_and(occluded, character.mask, occluded);
    cv::Mat image = character.colour;
    s.frame.copyTo(image, occluded);
    benchmark::DoNotOptimize(image.data);
  }
}
BENCHMARK(BM_CompositeBaseline)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
