#include "duet/io/clip_ops.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "duet/io/error.hpp"

namespace duet {
namespace {

// Source positions within this many frames of an integer are that frame: 120 → 30 fps then
// copies every 4th frame bit for bit instead of mixing in 1e-16 of a neighbour.
constexpr double kFrameSnap = 1e-9;

bool present(const MotionClip& clip, Eigen::Index f, Eigen::Index p) {
  return clip.positions_mm.row(f).segment<3>(3 * p).allFinite();
}

}  // namespace

MotionClip resample(const MotionClip& clip, double target_fps) {
  if (!(target_fps > 0.0) || !std::isfinite(target_fps)) {
    throw InvalidArgument(
        fmt::format("resample: target frame rate must be positive, got {}", target_fps));
  }
  if (clip.frames() == 0) throw InvalidArgument("resample: the clip has no frames");
  validate(clip, "resample");
  const double step = clip.fps / target_fps;  // source frames per output frame
  const double last_source = static_cast<double>(clip.frames() - 1);
  const auto output_frames =
      static_cast<Eigen::Index>(std::floor(last_source / step + kFrameSnap)) + 1;

  MotionClip out;
  out.point_names = clip.point_names;
  out.fps = target_fps;
  out.positions_mm.resize(output_frames, clip.positions_mm.cols());
  for (Eigen::Index k = 0; k < output_frames; ++k) {
    const double s = static_cast<double>(k) * step;
    auto i0 = static_cast<Eigen::Index>(std::floor(s));
    double w = s - static_cast<double>(i0);
    if (w > 1.0 - kFrameSnap) {
      ++i0;
      w = 0.0;
    }
    i0 = std::min(i0, clip.frames() - 1);
    if (w < kFrameSnap || i0 + 1 >= clip.frames()) {
      out.positions_mm.row(k) = clip.positions_mm.row(i0);
    } else {
      // A NaN in either neighbour makes the sample NaN: a gap is never bridged silently.
      out.positions_mm.row(k) =
          (1.0 - w) * clip.positions_mm.row(i0) + w * clip.positions_mm.row(i0 + 1);
    }
  }
  return out;
}

GapReport find_gaps(const MotionClip& clip) {
  GapReport report;
  const Eigen::Index n = clip.frames();
  for (Eigen::Index p = 0; p < clip.points(); ++p) {
    Eigen::Index f = 0;
    while (f < n) {
      if (present(clip, f, p)) {
        ++f;
        continue;
      }
      Gap gap;
      gap.point = clip.point_names[static_cast<std::size_t>(p)];
      gap.first_frame = f;
      while (f < n && !present(clip, f, p)) ++f;
      gap.last_frame = f - 1;
      gap.at_edge = gap.first_frame == 0 || gap.last_frame == n - 1;
      report.gaps.push_back(gap);
    }
  }
  return report;
}

GapReport fill_gaps(MotionClip& clip) {
  GapReport report = find_gaps(clip);
  const Eigen::Index n = clip.frames();
  for (const Gap& gap : report.gaps) {
    const Eigen::Index p = clip.index_of(gap.point);
    if (gap.first_frame == 0 && gap.last_frame == n - 1) {
      throw NumericalError(
          fmt::format("gap filling: point '{}' is missing in every frame", gap.point));
    }
    auto block = [&](Eigen::Index f) { return clip.positions_mm.row(f).segment<3>(3 * p); };
    const Eigen::RowVector3d before = gap.first_frame > 0
                                          ? Eigen::RowVector3d(block(gap.first_frame - 1))
                                          : Eigen::RowVector3d(block(gap.last_frame + 1));
    const Eigen::RowVector3d after =
        gap.last_frame < n - 1 ? Eigen::RowVector3d(block(gap.last_frame + 1)) : before;
    const auto span = static_cast<double>(gap.last_frame - gap.first_frame + 2);
    for (Eigen::Index f = gap.first_frame; f <= gap.last_frame; ++f) {
      if (gap.at_edge) {
        block(f) = before;
      } else {
        const double w = static_cast<double>(f - gap.first_frame + 1) / span;
        block(f) = (1.0 - w) * before + w * after;
      }
    }
    report.filled_samples += gap.last_frame - gap.first_frame + 1;
  }
  return report;
}

SceneTransform SceneTransform::inverse() const {
  SceneTransform inv;
  inv.rotation = rotation.transpose();
  inv.translation_mm = -(inv.rotation * translation_mm);
  return inv;
}

SceneTransform normalising_transform(const MotionClip& clip, const std::string& root,
                                     const std::string& left, const std::string& right) {
  const std::array<Eigen::Index, 3> index = {clip.index_of(root), clip.index_of(left),
                                             clip.index_of(right)};
  const std::array<const std::string*, 3> names = {&root, &left, &right};
  for (std::size_t i = 0; i < 3; ++i) {
    if (index[i] < 0) {
      throw InvalidArgument(
          fmt::format("scene normalisation: the clip has no point '{}'", *names[i]));
    }
  }
  // The first frame where all three points are present (frame 0 unless it has a gap).
  Eigen::Index f = 0;
  while (f < clip.frames() && !(present(clip, f, index[0]) && present(clip, f, index[1]) &&
                                present(clip, f, index[2]))) {
    ++f;
  }
  if (f == clip.frames()) {
    throw NumericalError(fmt::format(
        "scene normalisation: no frame has '{}', '{}' and '{}' all present", root, left, right));
  }
  const Eigen::Vector3d across = clip.point(f, index[1]) - clip.point(f, index[2]);
  // Y up, right-handed: facing forward F with up U, the person's left is U × F, so
  // F = (left − right) × U, which on the ground is (−Δz, 0, Δx).
  const double facing_x = -across.z();
  const double facing_z = across.x();
  if (std::hypot(facing_x, facing_z) < 1e-6) {
    throw NumericalError(fmt::format(
        "scene normalisation: '{}' and '{}' are vertically aligned at frame {}; no facing", left,
        right, f));
  }
  const double heading = std::atan2(facing_x, facing_z);  // angle from +Z towards +X
  SceneTransform transform;
  transform.rotation = Eigen::AngleAxisd(-heading, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d root_turned = transform.rotation * clip.point(f, index[0]);
  transform.translation_mm = Eigen::Vector3d(-root_turned.x(), 0.0, -root_turned.z());
  return transform;
}

namespace {
struct KnownAxes {
  const char* set;
  const char* root;
  const char* left;
  const char* right;
};
// Hips rather than shoulders where both exist: the pelvis turns less with the arms.
constexpr std::array<KnownAxes, 6> kKnownAxes = {{
    {"CMU BVH", "Hips", "LeftUpLeg", "RightUpLeg"},
    {"Bandai Namco BVH", "Hips", "UpperLeg_L", "UpperLeg_R"},
    {"CMU ASF", "root", "lfemur", "rfemur"},
    {"body vertices", "pelvis", "left_hip", "right_hip"},
    {"body vertices (upper body)", "chest", "left_shoulder", "right_shoulder"},
    // hhi: side 3 is taken as the left; README leaves the side open (see body_model.hpp).
    {"hhi", "torso", "shoulder_3", "shoulder_4"},
}};
}  // namespace

std::optional<BodyAxes> known_body_axes(const std::vector<std::string>& point_names) {
  auto has = [&point_names](const char* name) {
    return std::find(point_names.begin(), point_names.end(), name) != point_names.end();
  };
  for (const auto& known : kKnownAxes) {
    if (has(known.root) && has(known.left) && has(known.right))
      return BodyAxes{known.root, known.left, known.right};
  }
  return std::nullopt;
}

SceneTransform normalising_transform(const MotionClip& clip) {
  if (const auto axes = known_body_axes(clip.point_names))
    return normalising_transform(clip, axes->root, axes->left, axes->right);
  std::string sets;
  for (const auto& known : kKnownAxes) {
    sets += fmt::format("{}{} ({}, {}, {})", sets.empty() ? "" : "; ", known.set, known.root,
                        known.left, known.right);
  }
  throw InvalidArgument(
      "scene normalisation: no known root/left/right points in the clip; known: " + sets);
}

MotionClip transformed(const MotionClip& clip, const SceneTransform& transform) {
  validate(clip, "transformed");
  MotionClip out = clip;
  for (Eigen::Index p = 0; p < clip.points(); ++p) {
    auto block = out.positions_mm.middleCols<3>(3 * p);
    block = (clip.positions_mm.middleCols<3>(3 * p) * transform.rotation.transpose()).rowwise() +
            transform.translation_mm.transpose();
  }
  return out;
}

MotionClip slice_frames(const MotionClip& clip, Eigen::Index first, Eigen::Index count) {
  const Eigen::Index n = clip.frames();
  if (first < 0 || first > n) {
    throw InvalidArgument(fmt::format("slice: first frame {} outside 0..{}", first, n));
  }
  if (count < 0) count = n - first;
  if (first + count > n) {
    throw InvalidArgument(fmt::format("slice: frames {}..{} beyond the clip's {} frames", first,
                                      first + count - 1, n));
  }
  MotionClip out;
  out.point_names = clip.point_names;
  out.fps = clip.fps;
  out.positions_mm = clip.positions_mm.middleRows(first, count);
  return out;
}

MotionClip select_points(const MotionClip& clip, const std::vector<std::string>& names,
                         const std::string& source) {
  MotionClip out;
  out.point_names = names;
  out.fps = clip.fps;
  out.positions_mm.resize(clip.frames(), 3 * static_cast<Eigen::Index>(names.size()));
  for (std::size_t p = 0; p < names.size(); ++p) {
    const Eigen::Index from = clip.index_of(names[p]);
    if (from < 0)
      throw InvalidArgument(fmt::format("{}: has no point '{}' (the model's point {} of {})",
                                        source, names[p], p + 1, names.size()));
    out.positions_mm.middleCols(3 * static_cast<Eigen::Index>(p), 3) =
        clip.positions_mm.middleCols(3 * from, 3);
  }
  return out;
}

}  // namespace duet
