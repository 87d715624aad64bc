// `duet convert IN OUT [--unit U] [--fps F] [--drop-first N] [--normalise]`: any reader to any
// writer. Keeps the source rate and every frame unless told otherwise. BVH → BVH keeps
// the skeleton and channels; other outputs are point sets (pose CSV, TRC) in millimetres.
#include <fmt/format.h>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/bvh.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"

namespace duet::cli {
namespace {

struct ConvertArgs {
  std::string input;
  std::string output;
  double fps = 0.0;
  long drop_first = 0;
  bool normalise = false;
  MotionReadFlags read;
};

// What is done to a point clip: exactly the frames asked for dropped (no rest-pose detection:
// a conversion keeps what the file holds), no gap filling, resampled when --fps is given.
ClipPreparationOptions preparation(const ConvertArgs& args) {
  ClipPreparationOptions o;
  o.drop_first = args.drop_first;
  o.keep_rest_pose = true;
  o.fill_gaps = false;
  if (args.fps != 0.0) o.fps = args.fps;
  return o;
}

void validate(const ConvertArgs& args) {
  std::string problems;
  for (const std::string& p : preparation(args).problems())
    problems += "; " + with_flag_names(p, {{"drop_first", "--drop-first"}, {"fps", "--fps"}});
  if (format_from_extension(args.output).empty()) {
    problems += fmt::format("; cannot tell the output format of '{}' (use .csv, .trc or .bvh)",
                            args.output);
  }
  if (!problems.empty()) throw InvalidArgument("convert" + problems);
}

void convert_skeletal(const ConvertArgs& args, const LoadedMotion& loaded) {
  if (args.fps > 0.0 || args.normalise) {
    throw InvalidArgument(
        "convert: --fps and --normalise change point positions, which a BVH skeleton cannot "
        "take as they are; write a pose CSV or TRC instead");
  }
  SkeletalMotion motion = *loaded.skeletal;
  const Eigen::Index frames = motion.channel_values.rows();
  if (args.drop_first >= frames) {
    throw InvalidArgument(fmt::format("convert: --drop-first {} leaves no frames of {} in {}",
                                      args.drop_first, frames, args.input));
  }
  motion.channel_values = motion.channel_values.bottomRows(frames - args.drop_first).eval();
  write_bvh(args.output, motion);
}

void run(const ConvertArgs& args) {
  validate(args);
  const auto loaded = read_motion_reporting(args.input, args.read);
  if (format_from_extension(args.output) == "bvh") {
    if (!loaded.skeletal) {
      throw InvalidArgument(fmt::format(
          "convert: {} holds points, not joint angles; BVH output needs a skeleton (use .csv or "
          ".trc)",
          args.input));
    }
    convert_skeletal(args, loaded);
    return;
  }
  MotionClip clip = prepare_motion_clip(loaded.clip, args.input, preparation(args)).clip;
  if (args.normalise) clip = transformed(clip, normalising_transform(clip));
  write_motion(args.output, clip);
}

void setup(CLI::App& root) {
  auto args = std::make_shared<ConvertArgs>();
  auto* command = root.add_subcommand(
      "convert", "Convert motion between formats (BVH, AMC, C3D, TRC, text → CSV, TRC, BVH)");
  command->add_option("input", args->input, "motion file to read")->required();
  command->add_option("output", args->output, "file to write; format from the extension")
      ->required();
  command->add_option("--fps", args->fps,
                      "resample to this frame rate (default: keep the source's)");
  command->add_option("--drop-first", args->drop_first,
                      "drop this many frames at the start (e.g. 1 for the CMU BVH T-pose)");
  command->add_flag("--normalise", args->normalise,
                    "move and turn the scene so the root at frame 0 is at the origin facing +Z");
  add_motion_read_flags(command, args->read);
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(11, convert, setup);

}  // namespace duet::cli
