// `duet split --model DUAL --pair A B`: where a long pair's motion changes (thesis §7.2;
// docs/segment.md) — the standard-minus-windowed error curve, its top-hat peaks as split points —
// and the parts of the pair written as pose CSV files.
#include <fmt/format.h>

#include <filesystem>
#include <memory>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/model/model_file.hpp"
#include "duet/segment/split_points.hpp"
#include "plot.hpp"
#include "response_common.hpp"

namespace duet::cli {
namespace {

struct SplitArgs {
  std::string model;
  std::vector<std::string> pair;
  int element = 15;
  double threshold = -1.0;  // < 0: mean + 2 sd of the top-hat
  int min_distance = 1;
  int window = 10;
  FirstFrameFlags first;
  bool json = false;
  std::string plot_dir;
  std::string out_dir;
  MotionReadFlags read;
};

void run(const SplitArgs& a) {
  std::vector<std::string> problems;
  a.first.to_options(std::nullopt, problems);
  if (a.window < 2) problems.push_back(fmt::format("--window must be ≥ 2, got {}", a.window));
  SplitOptions split;
  split.element = a.element;
  split.min_distance = a.min_distance;
  if (a.threshold >= 0.0) split.threshold = a.threshold;
  try {
    split.validate();
  } catch (const InvalidArgument& e) {
    problems.push_back(
        with_flag_names(e.what(), {{"structuring element length", "--element"},
                                   {"minimum distance between splits", "--min-distance"},
                                   {"peak threshold", "--threshold"}}));
  }
  throw_if_problems(problems);

  const DualHmm model = DualHmm::load(a.model);
  PairReadFlags flags;
  flags.read = a.read;
  flags.fps = model.parts().fps;  // splits are frames of the input at the model's rate
  flags.first = a.first;
  const TrainingPair pair = read_pair_files(a.pair[0], a.pair[1], flags);
  ResponseOptions response = split_response_options();
  response.decoder.window = a.window;
  const PairSplit result = split_pair(model, pair, a.window, split, response);

  nlohmann::json parts = nlohmann::json::array();
  if (!a.out_dir.empty()) std::filesystem::create_directories(a.out_dir);
  for (std::size_t k = 0; k < result.split.parts.size(); ++k) {
    const FrameRange r = result.split.parts[k];
    nlohmann::json part = {{"begin", r.begin}, {"end", r.end}};
    if (!a.out_dir.empty()) {
      const auto base = std::filesystem::path(a.out_dir) / fmt::format("part_{}", k + 1);
      const std::string a_file = base.string() + "_a.csv";
      const std::string b_file = base.string() + "_b.csv";
      write_pose_csv(a_file, slice_frames(pair.a, r.begin, r.size()));
      write_pose_csv(b_file, slice_frames(pair.b, r.begin, r.size()));
      part["a_file"] = a_file;
      part["b_file"] = b_file;
    }
    parts.push_back(part);
  }
  if (!a.plot_dir.empty()) {
    std::filesystem::create_directories(a.plot_dir);
    write_line_plot_png(
        std::filesystem::path(a.plot_dir) / "split_errors.png",
        "Error of the generated B (standard vs windowed)", "frame", "error (mm)",
        {{"standard", result.curves.standard}, {"windowed", result.curves.windowed}});
    write_line_plot_png(std::filesystem::path(a.plot_dir) / "split_tophat.png",
                        fmt::format("e(t) and its top-hat (L = {}); splits at {}", a.element,
                                    fmt::join(result.split.splits, ", ")),
                        "frame", "mm",
                        {{"e = standard - windowed", result.curves.difference},
                         {"top-hat", result.split.top_hat},
                         {"threshold", Eigen::VectorXd::Constant(result.split.top_hat.size(),
                                                                 result.split.threshold)}});
  }

  if (a.json) {
    print_json({{"model", a.model},
                {"fps", model.parts().fps},
                {"frames", pair.a.frames()},
                {"element", a.element},
                {"threshold", result.split.threshold},
                {"window", a.window},
                {"splits", result.split.splits},
                {"peak_heights", result.split.peak_heights},
                {"parts", parts},
                {"curve",
                 {{"standard", vector_to_json(result.curves.standard)},
                  {"windowed", vector_to_json(result.curves.windowed)},
                  {"difference", vector_to_json(result.curves.difference)},
                  {"top_hat", vector_to_json(result.split.top_hat)}}}});
    return;
  }
  fmt::print("{} frames at {} fps; top-hat element {} frames, threshold {:.4g} mm\n",
             pair.a.frames(), model.parts().fps, a.element, result.split.threshold);
  fmt::print("splits: {}\n", fmt::join(result.split.splits, ", "));
  for (std::size_t k = 0; k < result.split.parts.size(); ++k) {
    const FrameRange r = result.split.parts[k];
    fmt::print("  part {}: frames {}–{} ({} frames)\n", k + 1, r.begin, r.end - 1, r.size());
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<SplitArgs>();
  auto* command = root.add_subcommand(
      "split", "Split a long pair where the motion changes (top-hat of the decoders' error gap)");
  command->add_option("--model", args->model, "dual model (duet train dual)")->required();
  command->add_option("--pair", args->pair, "A_FILE B_FILE: the long pair")
      ->required()
      ->expected(2);
  command->add_option("--element", args->element, "top-hat structuring element (frames)")
      ->capture_default_str();
  command->add_option("--threshold", args->threshold,
                      "peak height in mm (default: mean + 2 sd of the top-hat)");
  command->add_option("--min-distance", args->min_distance, "least frames between splits")
      ->capture_default_str();
  command->add_option("--window", args->window, "windowed Viterbi's window T")
      ->capture_default_str();
  add_first_frame_flags(command, args->first, "each file");
  command->add_flag("--json", args->json, "print splits, parts and curves as JSON");
  command->add_option("--plot", args->plot_dir, "write PNG plots of the curves here");
  command->add_option("--out-dir", args->out_dir, "write each part of A and B as pose CSV here");
  add_motion_read_flags(command, args->read);
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(75, split, setup);

}  // namespace duet::cli
