#include "train.hpp"

#include <fmt/format.h>

#include "duet/io/clip_ops.hpp"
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

MotionClip read_clip_for_model(const std::filesystem::path& path, const MotionReadFlags& flags,
                               double fps, long drop_first) {
  LoadedMotion loaded = read_motion_reporting(path, flags);
  if (drop_first > 0) {
    if (drop_first >= loaded.clip.frames()) {
      throw InvalidArgument(fmt::format("{}: --drop-first {} leaves no frames of {}", path.string(),
                                        drop_first, loaded.clip.frames()));
    }
    loaded.clip = slice_frames(loaded.clip, drop_first);
  }
  const GapReport gaps = fill_gaps(loaded.clip);
  if (gaps.filled_samples > 0) {
    warn(fmt::format("{}: filled {} missing point-frames in {} gaps by interpolation",
                     path.string(), gaps.filled_samples, gaps.gaps.size()));
  }
  if (loaded.clip.fps == fps) return loaded.clip;
  return resample(loaded.clip, fps);
}

Eigen::MatrixXd columns_for_points(const MotionClip& clip, const std::vector<std::string>& names,
                                   const std::string& path) {
  Eigen::MatrixXd out(clip.frames(), 3 * static_cast<Eigen::Index>(names.size()));
  for (std::size_t p = 0; p < names.size(); ++p) {
    const Eigen::Index source = clip.index_of(names[p]);
    if (source < 0) {
      throw InvalidArgument(fmt::format("{}: has no point '{}' (the model's point {} of {})", path,
                                        names[p], p + 1, names.size()));
    }
    out.middleCols(3 * static_cast<Eigen::Index>(p), 3) =
        clip.positions_mm.middleCols(3 * source, 3);
  }
  return out;
}

}  // namespace duet::cli
