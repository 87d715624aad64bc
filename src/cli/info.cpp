// `duet info FILE [--json]`: what a motion file holds — format, frames, rate, duration, point
// names, bounding box in mm, gaps.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <limits>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/clip_ops.hpp"

namespace duet::cli {
namespace {

struct InfoArgs {
  std::string path;
  bool json = false;
  MotionReadFlags read;
};

nlohmann::json describe(const std::string& path, const LoadedMotion& loaded) {
  const MotionClip& clip = loaded.clip;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (Eigen::Index f = 0; f < clip.frames(); ++f) {
    for (Eigen::Index p = 0; p < clip.points(); ++p) {
      const Eigen::Vector3d x = clip.point(f, p);
      if (!x.allFinite()) continue;
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
  }
  const GapReport gaps = find_gaps(clip);
  nlohmann::json j;
  j["file"] = path;
  j["format"] = loaded.format;
  j["frames"] = clip.frames();
  j["fps"] = clip.fps;
  j["duration_s"] = clip.duration_s();
  j["points"] = clip.point_names;
  if (lo.allFinite()) {
    j["bounding_box_mm"] = {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}};
  } else {
    j["bounding_box_mm"] = nullptr;
  }
  nlohmann::json gap_list = nlohmann::json::array();
  for (const auto& gap : gaps.gaps) {
    gap_list.push_back({{"point", gap.point},
                        {"first_frame", gap.first_frame},
                        {"last_frame", gap.last_frame},
                        {"at_edge", gap.at_edge}});
  }
  j["gaps"] = {
      {"count", gaps.gaps.size()}, {"missing_samples", gaps.filled_samples}, {"list", gap_list}};
  if (loaded.skeletal) {
    const auto& skeleton = loaded.skeletal->skeleton;
    int joints = 0;
    for (const auto& joint : skeleton.joints) joints += joint.end_site ? 0 : 1;
    j["skeleton"] = {{"joints", joints},
                     {"end_sites", static_cast<int>(skeleton.joints.size()) - joints},
                     {"channels", skeleton.channel_count()},
                     {"mm_per_unit", loaded.skeletal->mm_per_unit}};
  }
  return j;
}

void print_text(const nlohmann::json& j) {
  fmt::print("{}\n", j["file"].get<std::string>());
  fmt::print("  format     {}\n", j["format"].get<std::string>());
  fmt::print("  frames     {} at {:.4g} fps ({:.3f} s)\n", j["frames"].get<long>(),
             j["fps"].get<double>(), j["duration_s"].get<double>());
  if (j.contains("skeleton")) {
    const auto& s = j["skeleton"];
    fmt::print("  skeleton   {} joints + {} end sites, {} channels, 1 unit = {:.4g} mm\n",
               s["joints"].get<int>(), s["end_sites"].get<int>(), s["channels"].get<int>(),
               s["mm_per_unit"].get<double>());
  }
  const auto names = j["points"].get<std::vector<std::string>>();
  fmt::print("  points     {}: {}\n", names.size(), fmt::join(names, " "));
  if (!j["bounding_box_mm"].is_null()) {
    const auto lo = j["bounding_box_mm"]["min"].get<std::vector<double>>();
    const auto hi = j["bounding_box_mm"]["max"].get<std::vector<double>>();
    fmt::print("  bounds mm  x [{:.1f}, {:.1f}]  y [{:.1f}, {:.1f}]  z [{:.1f}, {:.1f}]\n", lo[0],
               hi[0], lo[1], hi[1], lo[2], hi[2]);
  }
  const auto& gaps = j["gaps"];
  fmt::print("  gaps       {} ({} missing point-frames)\n", gaps["count"].get<long>(),
             gaps["missing_samples"].get<long>());
  for (const auto& gap : gaps["list"]) {
    fmt::print("             {} frames {}–{}{}\n", gap["point"].get<std::string>(),
               gap["first_frame"].get<long>(), gap["last_frame"].get<long>(),
               gap["at_edge"].get<bool>() ? " (at an edge)" : "");
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<InfoArgs>();
  auto* command = root.add_subcommand("info",
                                      "Describe a motion file (format, frames, points, "
                                      "bounds, gaps)");
  command->add_option("file", args->path, "motion file (BVH, AMC, C3D, TRC, pose CSV, text)")
      ->required();
  command->add_flag("--json", args->json, "print the description as JSON");
  add_motion_read_flags(command, args->read);
  command->callback([args] {
    const auto loaded = read_motion_reporting(args->path, args->read);
    const auto description = describe(args->path, loaded);
    if (args->json) {
      print_json(description);
    } else {
      print_text(description);
    }
  });
}

}  // namespace

DUET_REGISTER_COMMAND(10, info, setup);

}  // namespace duet::cli
