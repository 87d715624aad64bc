// The `duet train` parent subcommand, shared by `train hmm`, `train dual` and
// `train combined`: each adds its own child to the one parent this returns. Also the input
// path the model commands share (read, then the library's clip preparation: first frames or an
// added rest pose dropped, gaps filled, resampled).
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

/// Reads a motion file with the flags and prepares it (prepare_motion_clip: `first` decides
/// what is dropped from the start, gaps are filled, docs/io.md §Clip preparation, and it is
/// resampled to `fps`), printing the warnings on standard error.
PreparedClip read_prepared_clip(const std::filesystem::path& path, const MotionReadFlags& flags,
                                double fps, const FirstFrameFlags& first = {});
/// The prepared clip alone.
MotionClip read_clip_for_model(const std::filesystem::path& path, const MotionReadFlags& flags,
                               double fps, const FirstFrameFlags& first = {});

/// The clip's columns in the order of `point_names` (3 per point). Throws InvalidArgument
/// naming the file and the first point it lacks.
Eigen::MatrixXd columns_for_points(const MotionClip& clip, const std::vector<std::string>& names,
                                   const std::string& path);

/// The clip as a model of points `names` sees it: its own points in that order, or, for a
/// model of body vertices (train hmm --vertices, or inputs of several skeletons), the clip's
/// vertices through the built-in mapping its points fit. Throws as columns_for_points.
MotionClip clip_for_model_points(const MotionClip& clip, const std::vector<std::string>& names,
                                 const std::string& path);

}  // namespace duet::cli
