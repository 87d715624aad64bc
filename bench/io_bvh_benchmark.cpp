// BVH parsing and forward kinematics on a real CMU file (22_14: 708 frames × 96 channels,
// 38 joints), against a straightforward FK baseline that builds full 4×4 transforms from
// AngleAxis products per joint per frame, as a first implementation would.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "duet/io/bvh.hpp"

namespace {

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("DUET_DATA"); env != nullptr && *env != '\0') return env;
  return DUET_BENCH_DATA_DEFAULT;
}

const std::string& cmu_text() {
  static const std::string text = [] {
    std::ifstream in(data_dir() / "cmu/22_14.bvh", std::ios::binary);
    std::ostringstream buffer;
    buffer << in.rdbuf();
    return buffer.str();
  }();
  return text;
}

bool have_data(benchmark::State& state) {
  if (cmu_text().empty()) {
    state.SkipWithError("cmu/22_14.bvh not found under DUET_DATA");
    return false;
  }
  return true;
}

duet::SkeletalMotion cmu_motion() {
  duet::ReadOptions options;
  options.mm_per_unit = duet::kCmuUnitMm;
  std::vector<std::string> warnings;
  return duet::parse_bvh(cmu_text(), "22_14.bvh", options, warnings);
}

// The baseline: per joint per frame, look the channel up by name, build AngleAxis rotations,
// compose Affine3d matrices, keep every world transform in a freshly allocated vector.
duet::MotionClip naive_forward_kinematics(const duet::SkeletalMotion& motion) {
  const auto& joints = motion.skeleton.joints;
  duet::MotionClip clip;
  clip.fps = motion.fps;
  for (const auto& joint : joints) clip.point_names.push_back(joint.name);
  clip.positions_mm.resize(motion.channel_values.rows(),
                           3 * static_cast<Eigen::Index>(joints.size()));
  for (Eigen::Index f = 0; f < motion.channel_values.rows(); ++f) {
    std::vector<Eigen::Affine3d> world;
    int column = 0;
    for (const auto& joint : joints) {
      Eigen::Affine3d local = Eigen::Affine3d::Identity();
      Eigen::Vector3d translation = joint.offset;
      Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
      for (duet::Channel channel : joint.channels) {
        const double v = motion.channel_values(f, column++);
        const std::string name = duet::channel_name(channel);
        const int axis = name[0] - 'X';
        if (name.find("position") != std::string::npos) {
          translation[axis] += v;
        } else {
          rotation =
              rotation *
              Eigen::AngleAxisd(v * M_PI / 180.0, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
        }
      }
      local.translate(translation);
      local.rotate(joint.axis * rotation * joint.axis.transpose());
      world.push_back(joint.parent < 0 ? local
                                       : world[static_cast<std::size_t>(joint.parent)] * local);
      clip.positions_mm.row(f).segment<3>(3 * static_cast<Eigen::Index>(world.size() - 1)) =
          world.back().translation().transpose() * motion.mm_per_unit;
    }
  }
  return clip;
}

void BM_ParseBvh(benchmark::State& state) {
  if (!have_data(state)) return;
  for (auto _ : state) benchmark::DoNotOptimize(cmu_motion());
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(cmu_text().size()));
}
BENCHMARK(BM_ParseBvh)->Unit(benchmark::kMillisecond);

void BM_ParseAndFk(benchmark::State& state) {
  if (!have_data(state)) return;
  for (auto _ : state) benchmark::DoNotOptimize(duet::forward_kinematics(cmu_motion()));
}
BENCHMARK(BM_ParseAndFk)->Unit(benchmark::kMillisecond);

// FK of the whole clip; items = frames, so items_per_second is frames per second.
template <duet::MotionClip (*Fk)(const duet::SkeletalMotion&)>
void BM_Fk(benchmark::State& state) {
  if (!have_data(state)) return;
  const duet::SkeletalMotion motion = cmu_motion();
  for (auto _ : state) benchmark::DoNotOptimize(Fk(motion));
  state.SetItemsProcessed(state.iterations() * motion.channel_values.rows());
}
BENCHMARK_TEMPLATE(BM_Fk, duet::forward_kinematics)
    ->Name("BM_FkPerFrame/duet")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Fk, naive_forward_kinematics)
    ->Name("BM_FkPerFrame/naive_baseline")
    ->Unit(benchmark::kMicrosecond);

// One frame through joint_transforms (what a caller wanting a single pose uses).
void BM_JointTransformsOneFrame(benchmark::State& state) {
  if (!have_data(state)) return;
  const duet::SkeletalMotion motion = cmu_motion();
  Eigen::Index frame = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(duet::joint_transforms(motion, frame));
    frame = (frame + 1) % motion.channel_values.rows();
  }
}
BENCHMARK(BM_JointTransformsOneFrame)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
