#include "duet/io/clip_preparation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "duet/io/error.hpp"

namespace duet {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double degrees(double radians) { return radians * 180.0 / std::numbers::pi; }

// Mean displacement (mm) of the points finite in both frames; NaN when none is.
double mean_step_mm(const MotionClip& clip, Eigen::Index from, Eigen::Index to) {
  double sum = 0.0;
  int count = 0;
  for (Eigen::Index p = 0; p < clip.points(); ++p) {
    const Eigen::Vector3d a = clip.point(from, p), b = clip.point(to, p);
    if (!a.allFinite() || !b.allFinite()) continue;
    sum += (b - a).norm();
    ++count;
  }
  return count > 0 ? sum / count : kNaN;
}

struct ArmPoints {
  const char* left_shoulder;
  const char* left_wrist;
  const char* right_shoulder;
  const char* right_wrist;
};
// The shoulder is the joint where the upper arm starts; the wrist where the forearm ends.
constexpr std::array<ArmPoints, 5> kArmPoints = {{
    {"LeftArm", "LeftHand", "RightArm", "RightHand"},  // CMU BVH
    {"lhumerus", "lwrist", "rhumerus", "rwrist"},      // CMU ASF
    {"UpperArm_L", "Hand_L", "UpperArm_R", "Hand_R"},  // Bandai Namco BVH
    {"shoulder_3", "hand_7", "shoulder_4", "hand_8"},  // hhi (side 3 taken as the left)
    {"left_shoulder", "left_wrist", "right_shoulder", "right_wrist"},  // body vertices
}};

struct ArmTest {
  bool out = false;
  double elevation_deg = kNaN;
};

ArmTest arm_is_out(const Eigen::Vector3d& shoulder, const Eigen::Vector3d& other_shoulder,
                   const Eigen::Vector3d& wrist, const RestPoseOptions& o) {
  ArmTest test;
  const Eigen::Vector3d arm = wrist - shoulder;
  const double length = arm.norm();
  const double shoulder_width = (shoulder - other_shoulder).norm();
  if (!(length > 0.0) || !(shoulder_width > 0.0)) return test;
  test.elevation_deg = degrees(std::asin(std::min(1.0, std::abs(arm.y()) / length)));
  const Eigen::Vector2d arm_ground(arm.x(), arm.z());
  const Eigen::Vector2d outward(shoulder.x() - other_shoulder.x(),
                                shoulder.z() - other_shoulder.z());
  if (arm_ground.norm() == 0.0 || outward.norm() == 0.0) return test;
  const double cos_off = arm_ground.normalized().dot(outward.normalized());
  const double off_line_deg = degrees(std::acos(std::clamp(cos_off, -1.0, 1.0)));
  test.out = test.elevation_deg <= o.max_arm_elevation_deg &&
             off_line_deg <= o.max_arm_off_line_deg &&
             length >= o.min_arm_to_shoulder_width * shoulder_width;
  return test;
}

}  // namespace

std::vector<std::string> RestPoseOptions::problems() const {
  std::vector<std::string> problems;
  if (!(jump_ratio > 1.0))
    problems.push_back(fmt::format("jump_ratio must be > 1, got {}", jump_ratio));
  if (!(min_jump_mm >= 0.0))
    problems.push_back(fmt::format("min_jump_mm must be ≥ 0, got {}", min_jump_mm));
  if (!(max_arm_elevation_deg > 0.0 && max_arm_elevation_deg <= 90.0))
    problems.push_back(
        fmt::format("max_arm_elevation_deg must be in (0, 90], got {}", max_arm_elevation_deg));
  if (!(max_arm_off_line_deg > 0.0 && max_arm_off_line_deg <= 180.0))
    problems.push_back(
        fmt::format("max_arm_off_line_deg must be in (0, 180], got {}", max_arm_off_line_deg));
  if (!(min_arm_to_shoulder_width >= 0.0))
    problems.push_back(
        fmt::format("min_arm_to_shoulder_width must be ≥ 0, got {}", min_arm_to_shoulder_width));
  return problems;
}

std::vector<std::string> ClipPreparationOptions::problems() const {
  std::vector<std::string> problems;
  if (drop_first && *drop_first < 0)
    problems.push_back(fmt::format("drop_first must be ≥ 0, got {}", *drop_first));
  if (fps && !(*fps > 0.0 && std::isfinite(*fps)))
    problems.push_back(fmt::format("fps must be > 0, got {}", *fps));
  for (const auto& p : rest_pose.problems()) problems.push_back("rest_pose: " + p);
  return problems;
}

void RestPoseOptions::validate() const { throw_problems("rest pose", problems()); }

void ClipPreparationOptions::validate() const { throw_problems("clip preparation", problems()); }

RestPoseEvidence examine_first_frame(const MotionClip& clip, const RestPoseOptions& options) {
  options.validate();
  RestPoseEvidence e;
  e.jump_mm = e.typical_step_mm = kNaN;
  e.left_arm_elevation_deg = e.right_arm_elevation_deg = kNaN;
  if (clip.frames() < 3) return e;

  e.jump_mm = mean_step_mm(clip, 0, 1);
  std::vector<double> steps;
  steps.reserve(static_cast<std::size_t>(clip.frames() - 2));
  for (Eigen::Index t = 1; t + 1 < clip.frames(); ++t) {
    const double step = mean_step_mm(clip, t, t + 1);
    if (std::isfinite(step)) steps.push_back(step);
  }
  if (!steps.empty()) {
    const auto middle = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
    std::nth_element(steps.begin(), middle, steps.end());
    e.typical_step_mm = *middle;
  }
  e.far_from_next = std::isfinite(e.jump_mm) && std::isfinite(e.typical_step_mm) &&
                    e.jump_mm >= options.min_jump_mm &&
                    e.jump_mm >= options.jump_ratio * e.typical_step_mm;

  for (const ArmPoints& names : kArmPoints) {
    const std::array<Eigen::Index, 4> index = {
        clip.index_of(names.left_shoulder), clip.index_of(names.left_wrist),
        clip.index_of(names.right_shoulder), clip.index_of(names.right_wrist)};
    if (std::any_of(index.begin(), index.end(), [](Eigen::Index i) { return i < 0; })) continue;
    std::array<Eigen::Vector3d, 4> at;
    for (std::size_t k = 0; k < 4; ++k) at[k] = clip.point(0, index[k]);
    if (!std::all_of(at.begin(), at.end(), [](const Eigen::Vector3d& v) { return v.allFinite(); }))
      break;
    e.arms_found = true;
    const ArmTest left = arm_is_out(at[0], at[2], at[1], options);
    const ArmTest right = arm_is_out(at[2], at[0], at[3], options);
    e.left_arm_elevation_deg = left.elevation_deg;
    e.right_arm_elevation_deg = right.elevation_deg;
    e.arms_out = left.out && right.out;
    break;
  }
  e.is_rest_pose = e.far_from_next && e.arms_out;
  return e;
}

namespace {

// Drops `count` frames (already decided), fills gaps and resamples.
void finish(PreparedClip& out, const std::string& name, Eigen::Index count,
            const ClipPreparationOptions& options) {
  if (count > 0) {
    if (count >= out.clip.frames()) {
      throw InvalidArgument(fmt::format("{}: dropping the first {} frames leaves none of {}", name,
                                        count, out.clip.frames()));
    }
    out.clip = slice_frames(out.clip, count);
  }
  out.dropped_first = count;
  if (options.fill_gaps) {
    out.gaps = fill_gaps(out.clip);
    if (out.gaps.filled_samples > 0) {
      out.warnings.push_back(
          fmt::format("{}: filled {} missing point-frames in {} gaps by interpolation", name,
                      out.gaps.filled_samples, out.gaps.gaps.size()));
    }
  }
  if (options.fps && out.clip.fps != *options.fps) out.clip = resample(out.clip, *options.fps);
}

std::string rest_pose_warning(const std::string& name, const RestPoseEvidence& e) {
  return fmt::format(
      "{}: frame 0 is an added rest pose (both arms out; {:.0f} mm from frame 1, {:.0f} times "
      "the clip's median step of {:.2g} mm); dropped it",
      name, e.jump_mm, e.jump_mm / e.typical_step_mm, e.typical_step_mm);
}

bool detects(const ClipPreparationOptions& options) {
  return !options.drop_first.has_value() && !options.keep_rest_pose;
}

}  // namespace

PreparedClip prepare_motion_clip(MotionClip clip, const std::string& name,
                                 const ClipPreparationOptions& options) {
  std::vector<PreparedClip> prepared = prepare_aligned_clips({std::move(clip)}, {name}, options);
  return std::move(prepared.front());
}

std::vector<PreparedClip> prepare_aligned_clips(std::vector<MotionClip> clips,
                                                const std::vector<std::string>& names,
                                                const ClipPreparationOptions& options) {
  options.validate();
  if (names.size() != clips.size())
    throw InvalidArgument(
        fmt::format("clip preparation: {} names for {} clips", names.size(), clips.size()));
  std::vector<PreparedClip> out(clips.size());
  for (std::size_t i = 0; i < clips.size(); ++i) out[i].clip = std::move(clips[i]);
  Eigen::Index drop = options.drop_first.value_or(0);
  if (detects(options)) {
    bool any = false;
    for (auto& p : out) {
      p.rest_pose = examine_first_frame(p.clip, options.rest_pose);
      any = any || p.rest_pose.is_rest_pose;
    }
    if (any) {
      drop = 1;
      const std::string* with_rest_pose = nullptr;
      for (std::size_t i = 0; i < out.size(); ++i)
        if (out[i].rest_pose.is_rest_pose && with_rest_pose == nullptr) with_rest_pose = &names[i];
      for (std::size_t i = 0; i < out.size(); ++i) {
        out[i].rest_pose_dropped = true;
        out[i].warnings.push_back(
            out[i].rest_pose.is_rest_pose
                ? rest_pose_warning(names[i], out[i].rest_pose)
                : fmt::format("{}: frame 0 dropped as well, to stay aligned with {}", names[i],
                              *with_rest_pose));
      }
    }
  }
  for (std::size_t i = 0; i < out.size(); ++i) finish(out[i], names[i], drop, options);
  return out;
}

}  // namespace duet
