#include "duet/io/motion_clip.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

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
  std::unordered_set<std::string_view> seen;
  for (const auto& name : clip.point_names) {
    if (!seen.insert(name).second) problems += fmt::format("; point name '{}' repeated", name);
  }
  if (!problems.empty()) throw InvalidArgument(what + ": invalid motion" + problems);
}

std::vector<std::string> make_point_names_unique(std::vector<std::string>& names) {
  // Hash sets throughout: a C3D file names up to 65 535 points, and an ordered set compares
  // strings about log2(n) = 16 times a lookup where a hash set compares once.
  {
    std::unordered_set<std::string_view> seen;
    seen.reserve(names.size());
    bool repeated = false;
    for (const auto& name : names) {
      if (!seen.insert(name).second) {
        repeated = true;
        break;
      }
    }
    if (!repeated) return {};
  }
  const std::unordered_set<std::string> original(names.begin(), names.end());
  std::unordered_set<std::string> taken;
  taken.reserve(names.size());
  // For each repeated name, in the order of its first repeat: its renamed copies.
  std::vector<std::string> order;
  std::unordered_map<std::string, std::vector<std::string>> renamed;
  // The next suffix to try per name: starting each repeat at _2 again made a label repeated n
  // times cost n² tries (a fuzzed C3D file with 65 535 equal labels took seconds).
  std::unordered_map<std::string, std::size_t> next_suffix;
  for (auto& name : names) {
    if (taken.insert(name).second) continue;
    auto& copies = renamed[name];
    if (copies.empty()) order.push_back(name);
    std::size_t& k = next_suffix.try_emplace(name, 2).first->second;
    std::string candidate;
    for (;; ++k) {
      candidate = fmt::format("{}_{}", name, k);
      if (!original.contains(candidate) && !taken.contains(candidate)) break;
    }
    ++k;
    taken.insert(candidate);
    copies.push_back(candidate);
    name = candidate;
  }
  std::vector<std::string> report;
  for (const auto& name : order) {
    const auto& copies = renamed[name];
    report.push_back(fmt::format("{} ({}x: {})", name, copies.size() + 1, fmt::join(copies, ", ")));
  }
  return report;
}

}  // namespace duet
