// Writing generated motion for other programs (docs/body.md §Inverse kinematics): a
// pose CSV or TRC as it is, or a BVH of a given skeleton whose joint angles are fitted to the
// generated positions by inverse kinematics (duet/body/skeleton_fit.hpp).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "duet/body/skeleton_fit.hpp"
#include "duet/io/motion_clip.hpp"
#include "duet/io/motion_file.hpp"

namespace duet::cli {

/// What write_generated_motion wrote: "csv", "trc" or "bvh"; `fit` for BVH.
struct GeneratedMotionExport {
  std::string format;
  std::optional<SkeletonFitReport> fit;
};

/// Appends to `problems` what is wrong with writing to `out` with `skeleton_path` (empty: none):
/// an extension other than .csv, .trc, .bvh; .bvh without a skeleton; a skeleton that is not a
/// .bvh file; a skeleton given for .csv or .trc. `out_flag` / `skeleton_flag` name the options in
/// the messages.
void check_generated_motion_output(const std::string& out, const std::string& skeleton_path,
                                   std::vector<std::string>& problems,
                                   const std::string& out_flag = "--out",
                                   const std::string& skeleton_flag = "--skeleton");

/// Writes `clip` (mm) to `path` by its extension — .csv pose CSV, .trc TRC, .bvh the skeleton of
/// the BVH file `skeleton_path` (read with `skeleton_read`: its unit guessed unless given) with
/// its joint angles fitted to the clip's points of the same names. Written atomically. Warnings
/// (points the skeleton lacks, frames with no usable point, the unit guess) go to standard error.
/// Throws InvalidArgument for the problems check_generated_motion_output lists or when no point
/// names a joint; ParseError / IoError for an unreadable skeleton.
GeneratedMotionExport write_generated_motion(const std::filesystem::path& path,
                                             const MotionClip& clip,
                                             const std::string& skeleton_path,
                                             const ReadOptions& skeleton_read = {},
                                             const SkeletonFitOptions& fit_options = {});

/// The fit's summary for --json output: points matched/ignored, RMS mean/max, largest point
/// error, mean and max iterations, frames without targets.
nlohmann::json fit_report_json(const SkeletonFitReport& report);

}  // namespace duet::cli
