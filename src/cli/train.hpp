// The `duet train` parent subcommand, shared by `train hmm` (issue #3), `train dual` and
// `train combined`: each adds its own child to the one parent this returns. Also the input
// path the model commands share (read, fill gaps, resample).
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "common.hpp"
#include "duet/io/motion_clip.hpp"

namespace duet::cli {

/// The "train" subcommand of `root`, created on the first call (it requires one child).
CLI::App* train_command(CLI::App& root);

/// Reads a motion file with the flags, fills its gaps by interpolation (warning how many
/// point-frames were filled, SPEC §2 "Missing data") and resamples it to `fps`.
MotionClip read_clip_for_model(const std::filesystem::path& path, const MotionReadFlags& flags,
                               double fps, long drop_first = 0);

/// The clip's columns in the order of `point_names` (3 per point). Throws InvalidArgument
/// naming the file and the first point it lacks.
Eigen::MatrixXd columns_for_points(const MotionClip& clip, const std::vector<std::string>& names,
                                   const std::string& path);

}  // namespace duet::cli
