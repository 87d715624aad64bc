// Exports of generated motion (docs/body.md §Inverse kinematics): see motion_export.hpp.
#include "motion_export.hpp"

#include <fmt/format.h>

#include <cmath>

#include "common.hpp"
#include "duet/io/bvh.hpp"
#include "duet/io/error.hpp"

namespace duet::cli {

void check_generated_motion_output(const std::string& out, const std::string& skeleton_path,
                                   std::vector<std::string>& problems, const std::string& out_flag,
                                   const std::string& skeleton_flag) {
  const std::string format = format_from_extension(out);
  if (format != "csv" && format != "trc" && format != "bvh") {
    problems.push_back(fmt::format("{} {}: write .csv (pose CSV), .trc or .bvh", out_flag, out));
    return;
  }
  if (format == "bvh" && skeleton_path.empty()) {
    problems.push_back(fmt::format(
        "{} {}: BVH output needs {} FILE.bvh, the skeleton to fit the joint angles of (e.g. B's "
        "own BVH)",
        out_flag, out, skeleton_flag));
  }
  if (!skeleton_path.empty() && format != "bvh") {
    problems.push_back(
        fmt::format("{} is only for .bvh output, not {} {}", skeleton_flag, out_flag, out));
  }
  if (!skeleton_path.empty() && format_from_extension(skeleton_path) != "bvh") {
    problems.push_back(
        fmt::format("{} {}: the skeleton must be a .bvh file", skeleton_flag, skeleton_path));
  }
}

GeneratedMotionExport write_generated_motion(const std::filesystem::path& path,
                                             const MotionClip& clip,
                                             const std::string& skeleton_path,
                                             const ReadOptions& skeleton_read,
                                             const SkeletonFitOptions& fit_options) {
  std::vector<std::string> problems;
  check_generated_motion_output(path.string(), skeleton_path, problems);
  if (!problems.empty()) {
    std::string message = "export:";
    for (std::size_t i = 0; i < problems.size(); ++i) message += (i ? "; " : " ") + problems[i];
    throw InvalidArgument(message);
  }
  GeneratedMotionExport result;
  result.format = format_from_extension(path);
  if (result.format != "bvh") {
    write_motion(path, clip);
    return result;
  }
  std::vector<std::string> warnings;
  const SkeletalMotion skeleton = read_bvh(skeleton_path, skeleton_read, warnings);
  for (const auto& w : warnings) warn(w);
  SkeletonFitReport report;
  const SkeletalMotion fitted =
      fit_skeleton(skeleton.skeleton, skeleton.mm_per_unit, clip, fit_options, &report,
                   fmt::format("{} onto the skeleton of {}", path.string(), skeleton_path));
  if (!report.ignored_points.empty()) {
    std::string names;
    for (const auto& n : report.ignored_points) names += (names.empty() ? "" : ", ") + n;
    warn(fmt::format("{}: {} point(s) have no joint in {} and are not fitted: {}", path.string(),
                     report.ignored_points.size(), skeleton_path, names));
  }
  if (report.frames_without_targets > 0) {
    warn(fmt::format("{}: {} frame(s) have no usable point and repeat the previous pose",
                     path.string(), report.frames_without_targets));
  }
  write_bvh(path, fitted);
  result.fit = std::move(report);
  return result;
}

nlohmann::json fit_report_json(const SkeletonFitReport& report) {
  const auto finite_or_null = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  return {
      {"matched_points", report.matched_points.size()},
      {"ignored_points", report.ignored_points},
      {"rms_mm_mean", finite_or_null(report.mean_rms_mm)},
      {"rms_mm_max", finite_or_null(report.max_rms_mm)},
      {"max_point_error_mm", finite_or_null(report.max_point_error_mm)},
      {"iterations_mean", report.iterations.size() ? report.iterations.cast<double>().mean() : 0.0},
      {"iterations_max", report.iterations.size() ? report.iterations.maxCoeff() : 0},
      {"frames_without_targets", report.frames_without_targets}};
}

}  // namespace duet::cli
