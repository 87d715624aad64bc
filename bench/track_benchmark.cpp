// Tracking benchmarks (docs/track.md): one likelihood evaluation (BodyTracker::energy, the
// sampled edge + region terms, with and without the foot term) against the straightforward
// baseline (render the whole silhouette mask with BodyRenderer::silhouette and compare every
// pixel with the observation), one frame's observation with and without the foot pixel, and
// one whole frame (BodyTracker::track, M × N evaluations plus resampling) at 320×240 and
// 768×576 on 1 and 2 threads, and its scaling with the particle count. The motion model is
// trained once on CMU 18_01 + 19_01 (body frame, 8 states); the frames are exact renders of
// 18_01's frame 10 through a camera 4 m away.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "duet/body/body_model.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/motion_file.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/track/body_tracker.hpp"
#include "duet/vision/camera_rig.hpp"

namespace {

namespace fs = std::filesystem;

fs::path data_dir() {
  const char* env = std::getenv("DUET_DATA");
  return env != nullptr ? fs::path(env) : fs::path(DUET_BENCH_DATA_DEFAULT);
}

struct Scene {
  duet::MotionModel model;
  duet::MotionClip clip;  // 18_01 at 30 fps without the T-pose
  bool ok = false;
};

const Scene& scene() {
  static const Scene s = [] {
    Scene out;
    const fs::path a_path = data_dir() / "cmu/18_01.bvh";
    const fs::path b_path = data_dir() / "cmu/19_01.bvh";
    if (!fs::exists(a_path) || !fs::exists(b_path)) return out;
    duet::ReadOptions read;
    read.mm_per_unit = duet::kCmuUnitMm;
    duet::MotionClip a = duet::read_motion(a_path, read).clip;
    duet::MotionClip b = duet::read_motion(b_path, read).clip;
    a = duet::resample(duet::slice_frames(a, 1), 30.0);
    b = duet::resample(duet::slice_frames(b, 1), 30.0);
    duet::MotionModelOptions options;
    options.frame = duet::CoordinateFrame::Body;
    options.hmm.states = 8;
    options.hmm.baum_welch.max_iterations = 10;
    out.model = duet::train_motion_model({a, b}, options);
    out.clip = a;
    out.ok = true;
    return out;
  }();
  return s;
}

constexpr Eigen::Index kFrame = 10;

// 4 m from the person, focal length scaled with the width so the person covers the same share
// of the image at every size (f = 300 px at 320 wide, ~55 % of the height).
duet::Camera camera_of_width(const duet::MotionClip& clip, int width) {
  const Eigen::Vector3d root = clip.point(kFrame, clip.index_of("Hips"));
  const Eigen::Vector3d target(root.x(), 900.0, root.z());
  return duet::look_at_camera(width, width * 3 / 4, 300.0 * width / 320.0,
                              target + Eigen::Vector3d(2800.0, 600.0, 2800.0), target);
}

struct Frame {
  duet::Camera camera;
  duet::TrackingObservation observation;
};

Frame make_frame(int width) {
  const Scene& s = scene();
  Frame f;
  f.camera = camera_of_width(s.clip, width);
  const auto mapping = *duet::find_vertex_mapping(s.clip.point_names);
  const duet::MotionClip vertices = duet::body_vertices(s.clip, mapping);
  const auto cones =
      duet::body_cones(duet::body_vertex_matrix(vertices, kFrame), duet::default_body_size());
  const duet::RenderedBody rendered = duet::render_shaded(f.camera, cones, duet::ShadingOptions{});
  f.observation = duet::make_observation(rendered.colour, rendered.mask);
  return f;
}

duet::BodyTrackerOptions tracker_options(int particles, int threads) {
  duet::BodyTrackerOptions o;
  o.annealing.layers = 10;
  o.annealing.particles = particles;
  o.annealing.threads = threads;
  return o;
}

// Arguments: width, foot term (0 off, 1 at the default weight, or 0.1 where that is 0). With the
// term on, every call here also finds the silhouette's foot on the floor (one pixel_to_plane),
// which track() does once a frame: an upper bound on the term's cost a particle.
void BM_Energy(benchmark::State& state) {
  if (!scene().ok) return state.SkipWithError("CMU data not found (DUET_DATA)");
  const Frame f = make_frame(static_cast<int>(state.range(0)));
  duet::BodyTrackerOptions options = tracker_options(256, 1);
  const double default_foot = options.foot_weight > 0.0 ? options.foot_weight : 0.1;
  options.foot_weight = state.range(1) != 0 ? default_foot : 0.0;
  const duet::BodyTracker tracker(f.camera, scene().model, options);
  const duet::BodyState truth =
      tracker.state_from_pose(scene().clip.positions_mm.row(kFrame).transpose());
  for (auto _ : state) benchmark::DoNotOptimize(tracker.energy(truth, f.observation));
  state.SetItemsProcessed(state.iterations());
}

// Baseline: the whole silhouette rendered, then the mean squared difference of every pixel
// against the smoothed observation (what a tracker without point sampling would do).
void BM_EnergyBaselineFullMask(benchmark::State& state) {
  if (!scene().ok) return state.SkipWithError("CMU data not found (DUET_DATA)");
  const Frame f = make_frame(static_cast<int>(state.range(0)));
  const duet::BodyTracker tracker(f.camera, scene().model, tracker_options(256, 1));
  const duet::BodyRenderer renderer(f.camera);
  const duet::BodyState truth =
      tracker.state_from_pose(scene().clip.positions_mm.row(kFrame).transpose());
  std::vector<duet::TruncatedCone> cones;
  cv::Mat mask, mask_float, difference;
  for (auto _ : state) {
    duet::body_cones(tracker.world_vertices(truth), duet::default_body_size(), cones);
    renderer.silhouette(cones, mask);
    mask.convertTo(mask_float, CV_32F, 1.0 / 255.0);
    cv::subtract(mask_float, f.observation.silhouette, difference);
    benchmark::DoNotOptimize(difference.dot(difference) / static_cast<double>(difference.total()));
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_TrackFrame(benchmark::State& state) {
  if (!scene().ok) return state.SkipWithError("CMU data not found (DUET_DATA)");
  const Frame f = make_frame(static_cast<int>(state.range(0)));
  const int particles = static_cast<int>(state.range(1));
  duet::BodyTrackerOptions options = tracker_options(particles, static_cast<int>(state.range(2)));
  if (state.range(3) == 0) options.foot_weight = 0.0;  // else the default
  duet::BodyTracker tracker(f.camera, scene().model, options);
  tracker.initialise(tracker.state_from_pose(scene().clip.positions_mm.row(kFrame).transpose()));
  long evaluations = 0;
  for (auto _ : state) evaluations += tracker.track(f.observation).report.evaluations;
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["evaluations_per_s"] =
      benchmark::Counter(static_cast<double>(evaluations), benchmark::Counter::kIsRate);
}

// The observation of one frame (edges, smoothed silhouette, coverage points) with and without
// the foot pixel (one connected-components pass over the cleaned mask).
void BM_MakeObservation(benchmark::State& state) {
  if (!scene().ok) return state.SkipWithError("CMU data not found (DUET_DATA)");
  const int width = static_cast<int>(state.range(0));
  const duet::Camera camera = camera_of_width(scene().clip, width);
  const auto mapping = *duet::find_vertex_mapping(scene().clip.point_names);
  const auto cones =
      duet::body_cones(duet::body_vertex_matrix(duet::body_vertices(scene().clip, mapping), kFrame),
                       duet::default_body_size());
  const duet::RenderedBody rendered = duet::render_shaded(camera, cones, duet::ShadingOptions{});
  duet::ObservationOptions options;
  options.locate_foot = state.range(1) != 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(duet::make_observation(rendered.colour, rendered.mask, options));
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_Energy)->ArgNames({"width", "foot"})->ArgsProduct({{320, 768}, {0, 1}});
BENCHMARK(BM_MakeObservation)
    ->ArgNames({"width", "foot"})
    ->ArgsProduct({{320, 768}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EnergyBaselineFullMask)->Arg(320)->Arg(768);
// Thesis setting 10 × 256: both image sizes, 1 and 2 threads (real time: the frame's wall
// clock, since two threads' CPU time would double-count).
// foot 1: the default options; foot 0: the same without the foot term.
BENCHMARK(BM_TrackFrame)
    ->ArgNames({"width", "particles", "threads", "foot"})
    ->Args({320, 256, 1, 1})
    ->Args({320, 256, 1, 0})
    ->Args({320, 256, 2, 1})
    ->Args({320, 256, 2, 0})
    ->Args({768, 256, 1, 1})
    ->Args({768, 256, 2, 1})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
// Scaling with particles at 320×240 on 2 threads.
BENCHMARK(BM_TrackFrame)
    ->ArgNames({"width", "particles", "threads", "foot"})
    ->ArgsProduct({{320}, {64, 128, 512, 1024}, {2}, {1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
