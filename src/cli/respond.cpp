// `duet respond`: person A's poses in, the character B's out, through a dual model and the
// settings it recorded (each flag overrides one) — a whole file at once, or a live stream of
// pose-CSV lines on standard input.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "common.hpp"
#include "duet/decode/response.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/text_table.hpp"
#include "motion_export.hpp"
#include "response_common.hpp"
#include "train.hpp"

namespace duet::cli {
namespace {

struct RespondArgs {
  std::string model;
  std::string input;
  std::string out;
  std::string out_skeleton;  // BVH whose skeleton a .bvh --out is fitted onto
  bool stream = false;
  FirstFrameFlags first;
  ResponseFlags response;
  MotionReadFlags read;
  bool json = false;
};

// The input A in the model's point order at the model's rate; NaN and missing points are
// errors here, not gaps to fill: a response to invented poses would hide the problem.
MotionClip read_input(const RespondArgs& a, const DualHmm& model) {
  std::vector<std::string> problems;
  ClipPreparationOptions preparation = a.first.to_options(std::nullopt, problems);
  throw_if_problems(problems);
  preparation.fill_gaps = false;
  PreparedClip prepared =
      prepare_motion_clip(read_motion_reporting(a.input, a.read).clip, a.input, preparation);
  warn_preparation(prepared);
  MotionClip clip = std::move(prepared.clip);
  if (clip.frames() == 0) throw InvalidArgument(fmt::format("{}: has no frames", a.input));
  MotionClip in_order;
  in_order.point_names = model.parts().point_names_a;
  in_order.fps = clip.fps;
  in_order.positions_mm = columns_for_points(clip, in_order.point_names, a.input);
  if (!in_order.positions_mm.allFinite()) {
    const auto& m = in_order.positions_mm;
    for (Eigen::Index t = 0; t < m.rows(); ++t) {
      for (Eigen::Index c = 0; c < m.cols(); ++c) {
        if (!std::isfinite(m(t, c))) {
          throw NumericalError(fmt::format("{}: frame {} point '{}' is missing or not finite",
                                           a.input, t, in_order.point_names[c / 3]));
        }
      }
    }
  }
  const double model_fps = model.parts().fps;
  if (std::abs(clip.fps - model_fps) > 1e-6 * model_fps) {
    warn(fmt::format("{}: {} fps resampled to the model's {} fps", a.input, clip.fps, model_fps));
    in_order = resample(in_order, model_fps);
  }
  // Within rounding of the model's rate: output times are f / model fps, as the stream's are.
  in_order.fps = model_fps;
  return in_order;
}

double median(std::vector<Eigen::Index> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? static_cast<double>(values[n / 2])
                    : 0.5 * static_cast<double>(values[n / 2 - 1] + values[n / 2]);
}

void run_batch(const RespondArgs& a, const DualHmm& model, const ResponseOptions& options) {
  const MotionClip input = read_input(a, model);
  const auto start = std::chrono::steady_clock::now();
  const ResponseResult result = respond(model, input, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const GeneratedMotionExport written = write_generated_motion(a.out, result.b, a.out_skeleton);

  const auto& lat = result.latency_frames;
  const double frames = static_cast<double>(std::max<Eigen::Index>(1, input.frames()));
  double mean_latency = 0.0;
  for (const Eigen::Index l : lat) mean_latency += static_cast<double>(l);
  mean_latency /= frames;
  nlohmann::json summary = {
      {"out", a.out},
      {"frames", input.frames()},
      {"fps", input.fps},
      {"decoder", to_string(options.decoder.kind)},
      {"trellis", to_string(options.trellis.rule)},
      {"smooth", options.smoothing.weights},
      {"mean_latency_frames", mean_latency},
      {"mean_latency_ms", 1000.0 * mean_latency / input.fps},
      {"latency_frames",
       {{"median", median(lat)},
        {"max", lat.empty() ? 0 : *std::max_element(lat.begin(), lat.end())}}},
      {"decode_us_per_frame", 1e6 * seconds / frames}};
  if (written.fit) {
    summary["skeleton"] = a.out_skeleton;
    summary["fit"] = fit_report_json(*written.fit);
  }
  if (a.json) {
    print_json(summary);
    return;
  }
  fmt::print(
      "{}: {} frames of B by the {} decoder; latency {:.2f} frames ({:.1f} ms) on "
      "average, {:.1f} µs per frame\n",
      a.out, input.frames(), to_string(options.decoder.kind), mean_latency,
      1000.0 * mean_latency / input.fps, 1e6 * seconds / frames);
  if (written.fit) {
    fmt::print("{}: fitted onto the skeleton of {}, IK RMS {:.3f} mm mean, {:.3f} mm max\n", a.out,
               a.out_skeleton, written.fit->mean_rms_mm, written.fit->max_rms_mm);
  }
}

// Standard input as pose CSV: header first, then one frame a line. Each decided B frame is
// written and flushed at once. Frames are taken to come at the model's rate (a live source is
// not resampled), so B's frame f is at time f / fps, exactly as in the batch output.
void run_stream(const DualHmm& model, const ResponseOptions& options) {
  const std::string source = "<stdin>";
  const auto& names_a = model.parts().point_names_a;
  std::string line;
  std::int64_t line_number = 0;
  if (!std::getline(std::cin, line)) {
    throw ParseError(source, FileLocation::at_line(1), "a pose CSV header (the input is empty)");
  }
  ++line_number;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const auto header = text_table::split_fields(line, ',');
  if (header.size() < 2 || header[0] != "frame" || header[1] != "time_s" ||
      (header.size() - 2) % 3 != 0) {
    throw ParseError(source, FileLocation::at_line(1),
                     "a pose CSV header frame,time_s,<point>_x,<point>_y,<point>_z,…");
  }
  // column[i]: where the model's A value i sits among the row's coordinates.
  std::vector<std::size_t> column(3 * names_a.size());
  for (std::size_t p = 0; p < names_a.size(); ++p) {
    std::size_t found = header.size();
    for (std::size_t h = 2; h + 2 < header.size(); h += 3) {
      if (header[h] == names_a[p] + "_x") found = h - 2;
    }
    if (found == header.size()) {
      throw InvalidArgument(fmt::format("{}: has no point '{}' (the model's A point {} of {})",
                                        source, names_a[p], p + 1, names_a.size()));
    }
    for (std::size_t k = 0; k < 3; ++k) column[3 * p + k] = found + k;
  }

  ResponseStream stream(model, options);
  const double fps = model.parts().fps;
  auto write = [fps](const std::vector<GeneratedFrame>& frames) {
    for (const auto& g : frames) {
      std::fputs(
          format_pose_csv_row(g.frame, static_cast<double>(g.frame) / fps, g.pose_mm).c_str(),
          stdout);
      std::fflush(stdout);
    }
  };
  std::fputs(format_pose_csv_header(model.parts().point_names_b).c_str(), stdout);
  std::fflush(stdout);
  Eigen::VectorXd pose(static_cast<Eigen::Index>(column.size()));
  while (std::getline(std::cin, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto fields = text_table::split_fields(line, ',');
    if (fields.size() != header.size()) {
      throw ParseError(
          source, FileLocation::at_line(line_number),
          fmt::format("{} fields as the header, got {}", header.size(), fields.size()));
    }
    double time_s = 0.0;
    if (!text_table::parse_double(fields[1], time_s)) {
      throw ParseError(source, FileLocation::at_line(line_number), "a time in seconds");
    }
    for (std::size_t i = 0; i < column.size(); ++i) {
      double v = 0.0;
      if (!text_table::parse_double(fields[2 + column[i]], v)) {
        throw ParseError(source, FileLocation::at_line(line_number),
                         fmt::format("a finite coordinate for '{}' (got '{}'; missing values "
                                     "cannot be answered live)",
                                     names_a[i / 3], fields[2 + column[i]]));
      }
      pose(static_cast<Eigen::Index>(i)) = v;
    }
    write(stream.push(pose));
  }
  if (stream.frames_pushed() == 0) {
    throw ParseError(source, FileLocation::at_line(line_number + 1), "at least one frame");
  }
  write(stream.finish());
}

void run(const RespondArgs& a) {
  std::vector<std::string> problems;
  // The flags are checked before the model is read (exit 2 for a bad flag, whatever the file).
  to_options(a.response, ResponseOptions{}, problems);
  a.first.to_options(std::nullopt, problems);
  if (!a.stream && a.input.empty()) problems.push_back("--input is required (or --stream)");
  if (!a.stream && a.out.empty()) problems.push_back("--out is required (or --stream)");
  if (!a.stream && !a.out.empty())
    check_generated_motion_output(a.out, a.out_skeleton, problems, "--out", "--out-skeleton");
  if (a.stream && !a.out_skeleton.empty())
    problems.push_back("--out-skeleton is for a .bvh --out, not --stream");
  if (a.stream && (!a.input.empty() || !a.out.empty())) {
    problems.push_back(
        "--stream reads standard input and writes standard output: no --input/--out");
  }
  throw_if_problems(problems);
  const DualHmm model = DualHmm::load(a.model);
  // The model's recorded settings, each flag given overriding its own.
  const ResponseOptions options =
      to_options(a.response, recorded_response_options(model), problems);
  throw_if_problems(problems);
  if (a.stream) {
    run_stream(model, options);
  } else {
    run_batch(a, model, options);
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<RespondArgs>();
  auto* command = root.add_subcommand(
      "respond", "Generate the character B's response to person A's motion (thesis ch. 6)");
  command->add_option("--model", args->model, "dual model file (duet train dual)")->required();
  command->add_option("--input", args->input, "A's motion file");
  command->add_option("--out", args->out,
                      "B's motion file: .csv (pose CSV), .trc, or .bvh (with --out-skeleton)");
  // Not --skeleton: that is the shared reading option (the ASF of an AMC input).
  command->add_option("--out-skeleton", args->out_skeleton,
                      "BVH whose skeleton a .bvh --out uses (e.g. B's own BVH): joint angles "
                      "fitted to B's points by inverse kinematics");
  command->add_flag("--stream", args->stream,
                    "read A as pose-CSV lines on standard input, write B's lines to standard "
                    "output as each is decided");
  add_first_frame_flags(command, args->first, "the input");
  add_response_flags(command, args->response, /*with_decoder=*/true);
  add_motion_read_flags(command, args->read);
  command->add_flag("--json", args->json, "print a JSON summary");
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(46, respond, setup);

}  // namespace duet::cli
