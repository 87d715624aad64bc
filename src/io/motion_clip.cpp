#include "duet/io/motion_clip.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>

#include "duet/io/error.hpp"

namespace duet {

Eigen::Index MotionClip::index_of(const std::string& name) const {
  for (std::size_t i = 0; i < point_names.size(); ++i) {
    if (point_names[i] == name) return static_cast<Eigen::Index>(i);
  }
  return -1;
}

void validate(const MotionClip& clip, const std::string& what) {
  std::string problems;
  if (!(clip.fps > 0.0) || !std::isfinite(clip.fps)) {
    problems += fmt::format("; frame rate must be positive and finite, got {}", clip.fps);
  }
  if (clip.positions_mm.cols() != 3 * clip.points()) {
    problems += fmt::format("; {} columns for {} points (expected {})", clip.positions_mm.cols(),
                            clip.points(), 3 * clip.points());
  }
  std::set<std::string> seen;
  for (const auto& name : clip.point_names) {
    if (!seen.insert(name).second) problems += fmt::format("; point name '{}' repeated", name);
  }
  if (!problems.empty()) throw InvalidArgument(what + ": invalid motion" + problems);
}

}  // namespace duet
