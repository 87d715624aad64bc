#include "train.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "duet/body/body_model.hpp"
#include "duet/io/error.hpp"

namespace duet::cli {

CLI::App* train_command(CLI::App& root) {
  for (CLI::App* existing : root.get_subcommands([](CLI::App*) { return true; })) {
    if (existing->get_name() == "train") return existing;
  }
  CLI::App* train = root.add_subcommand("train", "Train motion models from motion capture");
  train->require_subcommand(1);
  return train;
}

PreparedClip read_prepared_clip(const std::filesystem::path& path, const MotionReadFlags& flags,
                                double fps, const FirstFrameFlags& first) {
  std::vector<std::string> problems;
  const ClipPreparationOptions options = first.to_options(fps, problems);
  if (!problems.empty()) throw InvalidArgument(fmt::format("{}", fmt::join(problems, "; ")));
  PreparedClip prepared =
      prepare_motion_clip(read_motion_reporting(path, flags).clip, path.string(), options);
  warn_preparation(prepared);
  return prepared;
}

MotionClip read_clip_for_model(const std::filesystem::path& path, const MotionReadFlags& flags,
                               double fps, const FirstFrameFlags& first) {
  return read_prepared_clip(path, flags, fps, first).clip;
}

Eigen::MatrixXd columns_for_points(const MotionClip& clip, const std::vector<std::string>& names,
                                   const std::string& path) {
  return select_points(clip, names, path).positions_mm;
}

MotionClip clip_for_model_points(const MotionClip& clip, const std::vector<std::string>& names,
                                 const std::string& path) {
  const auto has_all = [&names](const MotionClip& c) {
    return std::all_of(names.begin(), names.end(),
                       [&c](const std::string& n) { return c.index_of(n) >= 0; });
  };
  const auto& vertex_names = body_vertex_names();
  const bool model_of_vertices =
      !names.empty() && std::all_of(names.begin(), names.end(), [&](const std::string& n) {
        return std::find(vertex_names.begin(), vertex_names.end(), n) != vertex_names.end();
      });
  MotionClip source = clip;
  if (!has_all(clip) && model_of_vertices) {
    if (const auto mapping = find_vertex_mapping(clip.point_names))
      source = body_vertices(clip, *mapping);
  }
  MotionClip out;
  out.point_names = names;
  out.fps = source.fps;
  out.positions_mm = columns_for_points(source, names, path);
  return out;
}

}  // namespace duet::cli
