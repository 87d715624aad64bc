// `duet export --motion FILE --out FILE [--skeleton BVH] [--json]`: generated (or any) motion to
// the formats animation packages import — pose CSV, TRC, or BVH on a given skeleton fitted by
// inverse kinematics (docs/body.md §Inverse kinematics). The JSON summary reports the fit's RMS
// residual.
#include <fmt/format.h>

#include <map>
#include <memory>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/text_table.hpp"
#include "motion_export.hpp"
#include "response_common.hpp"

namespace duet::cli {
namespace {

struct ExportArgs {
  std::string motion;
  std::string out;
  std::string skeleton;
  std::string skeleton_unit;
  std::vector<std::string> weights;
  MotionReadFlags read;  // its `skeleton` (ASF for AMC input) stays empty: --skeleton is the BVH
  bool json = false;
};

// "NAME=W" pairs into fit weights; appends what is wrong to `problems`.
std::map<std::string, double> parse_weights(const std::vector<std::string>& items,
                                            std::vector<std::string>& problems) {
  std::map<std::string, double> weights;
  for (const auto& item : items) {
    const std::size_t eq = item.rfind('=');
    double w = 0.0;
    if (eq == std::string::npos || eq == 0 ||
        !text_table::parse_double(std::string_view(item).substr(eq + 1), w) || !(w >= 0.0)) {
      problems.push_back(
          fmt::format("--weight wants POINT=W with W ≥ 0 (e.g. Head=2), got '{}'", item));
      continue;
    }
    weights[item.substr(0, eq)] = w;
  }
  return weights;
}

void run(const ExportArgs& a) {
  std::vector<std::string> problems;
  check_generated_motion_output(a.out, a.skeleton, problems);
  SkeletonFitOptions fit;
  fit.point_weights = parse_weights(a.weights, problems);
  ReadOptions skeleton_read;
  if (!a.skeleton_unit.empty()) {
    try {
      skeleton_read.mm_per_unit = parse_length_unit(a.skeleton_unit);
    } catch (const InvalidArgument& e) {
      problems.push_back(fmt::format("--skeleton-unit: {}", e.what()));
    }
  }
  if (!a.weights.empty() && format_from_extension(a.out) != "bvh")
    problems.push_back("--weight is only for .bvh output");
  throw_if_problems(problems);

  const MotionClip clip = read_motion_reporting(a.motion, a.read).clip;
  const GeneratedMotionExport result =
      write_generated_motion(a.out, clip, a.skeleton, skeleton_read, fit);

  nlohmann::json summary = {{"out", a.out},
                            {"format", result.format},
                            {"frames", clip.frames()},
                            {"fps", clip.fps},
                            {"points", clip.points()}};
  if (result.fit) {
    summary["skeleton"] = a.skeleton;
    summary["fit"] = fit_report_json(*result.fit);
  }
  if (a.json) {
    print_json(summary);
    return;
  }
  if (result.fit) {
    fmt::print(
        "{}: {} frames on the skeleton of {}; IK fit RMS {:.3f} mm mean, {:.3f} mm max "
        "({} points fitted)\n",
        a.out, clip.frames(), a.skeleton, result.fit->mean_rms_mm, result.fit->max_rms_mm,
        result.fit->matched_points.size());
  } else {
    fmt::print("{}: {} frames, {} points ({})\n", a.out, clip.frames(), clip.points(),
               result.format);
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<ExportArgs>();
  auto* command = root.add_subcommand(
      "export", "Write motion as pose CSV, TRC, or BVH on a skeleton fitted by inverse kinematics");
  command->add_option("--motion", args->motion, "motion file to read (e.g. duet respond's output)")
      ->required();
  command->add_option("--out", args->out, "file to write: .csv, .trc or .bvh")->required();
  command->add_option("--skeleton,--out-skeleton", args->skeleton,
                      "BVH whose skeleton the .bvh output uses (e.g. B's own BVH); its joints "
                      "are matched to the motion's points by name");
  command->add_option("--skeleton-unit", args->skeleton_unit,
                      "length unit of the skeleton BVH (default: guessed from its height)");
  command->add_option("--weight", args->weights,
                      "POINT=W: weight of a point in the fit (default 1; 0 leaves it out)");
  command->add_option("--unit", args->read.unit,
                      "length unit of --motion where the file does not say: mm, cm, m, inch, cmu");
  command->add_flag("--lenient", args->read.lenient,
                    "read what can be read unambiguously from a slightly wrong file");
  command->add_option("--columns", args->read.columns, "column spec for point-text input");
  command->add_flag("--json", args->json, "print a JSON summary");
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(49, export, setup);

}  // namespace duet::cli
