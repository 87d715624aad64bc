// Clip operations on the hot path of every pipeline run: resampling 120 → 30 fps and computing
// body vertices, each against a straightforward per-frame, per-name baseline in this binary.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "duet/body/body_model.hpp"
#include "duet/io/clip_ops.hpp"

namespace {

duet::MotionClip random_clip(Eigen::Index frames, const std::vector<std::string>& names) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 300.0);
  duet::MotionClip clip;
  clip.point_names = names;
  clip.fps = 120.0;
  clip.positions_mm = Eigen::MatrixXd::NullaryExpr(
      frames, 3 * static_cast<Eigen::Index>(names.size()), [&] { return normal(rng); });
  return clip;
}

std::vector<std::string> generic_names(int points) {
  std::vector<std::string> names;
  for (int p = 0; p < points; ++p) names.push_back(fmt::format("p{}", p));
  return names;
}

// All point names a CMU BVH clip has that the cmu-bvh mapping reads (plus a few unused).
std::vector<std::string> cmu_names() {
  std::vector<std::string> names = {"Hips", "LHipJoint", "RHipJoint", "LowerBack"};
  for (const auto& sources : duet::builtin_vertex_mapping("cmu-bvh").sources) {
    for (const auto& [name, weight] : sources) {
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    }
  }
  return names;
}

// Baseline: per output frame and coordinate, the textbook formula with std::floor.
duet::MotionClip resample_baseline(const duet::MotionClip& clip, double target_fps) {
  duet::MotionClip out;
  out.point_names = clip.point_names;
  out.fps = target_fps;
  const double span = static_cast<double>(clip.frames() - 1) / clip.fps;
  const auto frames = static_cast<Eigen::Index>(std::floor(span * target_fps + 1e-9)) + 1;
  out.positions_mm.resize(frames, clip.positions_mm.cols());
  for (Eigen::Index k = 0; k < frames; ++k) {
    const double s = static_cast<double>(k) / target_fps * clip.fps;
    const auto i = std::min(static_cast<Eigen::Index>(s), clip.frames() - 2);
    const double w = s - static_cast<double>(i);
    for (Eigen::Index c = 0; c < clip.positions_mm.cols(); ++c) {
      out.positions_mm(k, c) = (1 - w) * clip.positions_mm(i, c) + w * clip.positions_mm(i + 1, c);
    }
  }
  return out;
}

// Baseline: per frame and vertex, look the names up and accumulate a Vector3d.
duet::MotionClip body_vertices_baseline(const duet::MotionClip& clip,
                                        const duet::VertexMapping& m) {
  duet::MotionClip out;
  out.fps = clip.fps;
  int present = 0;
  for (int v = 0; v < duet::kBodyVertexCount; ++v) present += m.sources[v].empty() ? 0 : 1;
  out.positions_mm.resize(clip.frames(), 3 * present);
  for (Eigen::Index f = 0; f < clip.frames(); ++f) {
    int column = 0;
    for (int v = 0; v < duet::kBodyVertexCount; ++v) {
      if (m.sources[v].empty()) continue;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (const auto& [name, weight] : m.sources[v])
        sum += weight * clip.point(f, clip.index_of(name));
      out.positions_mm.row(f).segment<3>(3 * column++) = sum.transpose();
    }
  }
  return out;
}

void BM_Resample(benchmark::State& state) {
  const auto clip = random_clip(state.range(0), generic_names(31));
  const double target = state.range(1) == 0 ? 30.0 : 25.0;  // 30: exact copies; 25: interpolation
  for (auto _ : state) benchmark::DoNotOptimize(duet::resample(clip, target));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
void BM_ResampleBaseline(benchmark::State& state) {
  const auto clip = random_clip(state.range(0), generic_names(31));
  const double target = state.range(1) == 0 ? 30.0 : 25.0;
  for (auto _ : state) benchmark::DoNotOptimize(resample_baseline(clip, target));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Resample)->ArgsProduct({{1200, 12000}, {0, 1}});
BENCHMARK(BM_ResampleBaseline)->ArgsProduct({{1200, 12000}, {0, 1}});

void BM_BodyVertices(benchmark::State& state) {
  const auto clip = random_clip(state.range(0), cmu_names());
  const auto mapping = duet::builtin_vertex_mapping("cmu-bvh");
  for (auto _ : state) benchmark::DoNotOptimize(duet::body_vertices(clip, mapping));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
void BM_BodyVerticesBaseline(benchmark::State& state) {
  const auto clip = random_clip(state.range(0), cmu_names());
  const auto mapping = duet::builtin_vertex_mapping("cmu-bvh");
  for (auto _ : state) benchmark::DoNotOptimize(body_vertices_baseline(clip, mapping));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_BodyVertices)->Arg(300)->Arg(3000)->Arg(30000);
BENCHMARK(BM_BodyVerticesBaseline)->Arg(300)->Arg(3000)->Arg(30000);

}  // namespace

BENCHMARK_MAIN();
