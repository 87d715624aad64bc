// `duet report --out report.html [--model M --input FILE…] [--metrics JSON…] [--errors CSV…]
// [--stills PNG…] [--viewer HREF] [--title T] [--json]` (docs/cli.md §Pages): one
// self-contained HTML page of metrics tables, per-frame error charts, the model pictures of the
// thesis and stills, drawn with Vega-Lite (report_page.hpp says what each chart shows).
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/text_table.hpp"
#include "duet/model/dual_hmm.hpp"
#include "duet/model/model_file.hpp"
#include "duet/model/motion_model.hpp"
#include "report_page.hpp"
#include "response_common.hpp"
#include "train.hpp"

namespace duet::cli {
namespace {

namespace fs = std::filesystem;

struct ReportArgs {
  std::string out;
  std::string model;
  std::vector<std::string> inputs;
  std::vector<std::string> metrics;
  std::vector<std::string> errors;
  std::vector<std::string> stills;
  std::vector<std::string> captions;
  std::string viewer;
  std::string title = "duet report";
  std::string subtitle;
  double sigma = ModelPictureOptions{}.sigma;
  double min_transition = ModelPictureOptions{}.transition_threshold;
  FirstFrameFlags first;
  bool json = false;
  MotionReadFlags read;
};

ModelPictureOptions picture_options(const ReportArgs& a) {
  ModelPictureOptions options;
  options.sigma = a.sigma;
  options.transition_threshold = a.min_transition;
  return options;
}

void validate(const ReportArgs& a) {
  std::vector<std::string> problems;
  const fs::path out(a.out);
  if (fs::is_directory(out)) problems.push_back(fmt::format("--out '{}' is a folder", a.out));
  if (out.has_parent_path() && !fs::is_directory(out.parent_path()))
    problems.push_back(fmt::format("--out '{}': the folder '{}' does not exist", a.out,
                                   out.parent_path().string()));
  if (!a.inputs.empty() && a.model.empty()) problems.push_back("--input needs --model");
  if (a.model.empty() && a.metrics.empty() && a.errors.empty() && a.stills.empty() &&
      a.viewer.empty())
    problems.push_back(
        "nothing to report: give at least one of --model, --metrics, --errors, --stills, --viewer");
  if (!a.captions.empty() && a.captions.size() != a.stills.size())
    problems.push_back(fmt::format("--captions gives {} captions for {} --stills (one each)",
                                   a.captions.size(), a.stills.size()));
  for (const std::string& p : picture_options(a).problems())
    problems.push_back(
        with_flag_names(p, {{"sigma", "--sigma"}, {"transition threshold", "--min-transition"}}));
  a.first.to_options(std::nullopt, problems);
  // Input files that are missing are listed now, with the options, rather than one at a time.
  const auto check_files = [&](const std::vector<std::string>& files, const char* option) {
    for (const auto& f : files)
      if (!fs::is_regular_file(f))
        problems.push_back(fmt::format("{} '{}' is not a file", option, f));
  };
  if (!a.model.empty()) check_files({a.model}, "--model");
  check_files(a.inputs, "--input");
  check_files(a.metrics, "--metrics");
  check_files(a.errors, "--errors");
  check_files(a.stills, "--stills");
  throw_if_problems(problems);
}

// One chart from a CSV with a header row and one column per series, as `duet eval respond
// --plot` (frame,<decoder>_mm,…) and `duet eval track --plot` (frame,time_s,error_mm) write.
// "frame" is the x axis (else "time_s", else the row number); "time_s" is never a series.
ErrorChart read_error_csv(const std::string& path) {
  const std::string text = text_table::read_file(path);
  const auto lines = text_table::split_lines(text);
  std::vector<text_table::Line> rows;
  for (const auto& line : lines)
    if (!line.text.empty()) rows.push_back(line);
  if (rows.empty())
    throw ParseError(path, FileLocation::at_line(1),
                     "a header row naming the columns (e.g. frame,standard_mm,windowed_mm)");
  std::vector<std::string> names;
  for (std::string_view field : text_table::split_fields(rows[0].text, ',')) {
    while (!field.empty() && field.front() == ' ') field.remove_prefix(1);
    while (!field.empty() && field.back() == ' ') field.remove_suffix(1);
    names.emplace_back(field);
  }
  int x_column = -1;
  bool x_is_time = false;
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (names[c].empty())
      throw ParseError(path, FileLocation::at_line(rows[0].number),
                       fmt::format("a name for column {} of the header", c + 1));
    if (names[c] == "frame") x_column = static_cast<int>(c);
  }
  if (x_column < 0)
    for (std::size_t c = 0; c < names.size(); ++c)
      if (names[c] == "time_s") {
        x_column = static_cast<int>(c);
        x_is_time = true;
      }
  ErrorChart chart;
  chart.title = fs::path(path).stem().string();
  chart.x_label = x_is_time ? "time (s)" : "frame";
  std::vector<std::size_t> series_columns;
  bool all_mm = true;
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (static_cast<int>(c) == x_column || names[c] == "time_s" || names[c] == "frame") continue;
    series_columns.push_back(c);
    std::string label = names[c];
    if (label.ends_with("_mm")) {
      label.resize(label.size() - 3);
    } else {
      all_mm = false;
    }
    chart.series.emplace_back(label, std::vector<double>{});
  }
  if (series_columns.empty())
    throw ParseError(path, FileLocation::at_line(rows[0].number),
                     "at least one column of values besides frame and time_s");
  chart.y_label = all_mm ? "error (mm)" : "value";
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const auto fields = text_table::split_fields(rows[r].text, ',');
    if (fields.size() != names.size())
      throw ParseError(
          path, FileLocation::at_line(rows[r].number),
          fmt::format("{} fields as the header has, got {}", names.size(), fields.size()));
    const auto number = [&](std::size_t c) {
      double v = std::numeric_limits<double>::quiet_NaN();
      if (!text_table::is_missing(fields[c]) && !text_table::parse_double(fields[c], v))
        throw ParseError(path, FileLocation::at_line(rows[r].number),
                         fmt::format("a number (or an empty field / nan for a gap) in column "
                                     "'{}', got '{}'",
                                     names[c], fields[c]));
      return v;
    };
    if (x_column >= 0) {
      const double x = number(static_cast<std::size_t>(x_column));
      if (!std::isfinite(x))
        throw ParseError(path, FileLocation::at_line(rows[r].number),
                         fmt::format("a value in the x column '{}'", names[x_column]));
      chart.x.push_back(x);
    } else {
      chart.x.push_back(static_cast<double>(r - 1));
    }
    for (std::size_t s = 0; s < series_columns.size(); ++s)
      chart.series[s].second.push_back(number(series_columns[s]));
  }
  if (chart.x.empty())
    throw ParseError(path, FileLocation::at_line(rows[0].number + 1),
                     "at least one row of values after the header");
  return chart;
}

nlohmann::json read_metrics(const std::string& path) {
  const std::string text = text_table::read_file(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ParseError(path, FileLocation::at_byte(static_cast<std::int64_t>(e.byte)),
                     fmt::format("JSON ({})", e.what()));
  }
}

// A unique key for a file's section, from its stem.
std::string section_name(const nlohmann::json& metrics, const std::string& path) {
  const std::string stem = fs::path(path).stem().string();
  std::string name = stem;
  for (int i = 2; metrics.contains(name); ++i) name = fmt::format("{} ({})", stem, i);
  return name;
}

ModelPictures pictures_of(const ReportArgs& a, const ModelPictureOptions& options) {
  const ModelFileContents file = read_model_file(a.model);
  if (file.kind == "dual") {
    if (!a.inputs.empty())
      warn("--input is ignored for a dual model: its pictures show person A's training frames");
    ModelPictures p = model_pictures(DualHmm::load(a.model), options);
    p.label = fmt::format("{} (dual model, person A's training frames)",
                          fs::path(a.model).filename().string());
    return p;
  }
  const MotionModel model = load_motion_model(a.model);
  std::vector<MotionClip> clips;
  for (const std::string& path : a.inputs) {
    MotionClip clip = read_clip_for_model(path, a.read, model.fps, a.first);
    clip.positions_mm = columns_for_points(clip, model.points, path);
    clip.point_names = model.points;
    clips.push_back(std::move(clip));
  }
  ModelPictures p = model_pictures(model, clips, options);
  p.label = fs::path(a.model).filename().string();
  return p;
}

void run(const ReportArgs& a) {
  validate(a);
  ReportContent content;
  content.title = a.title;
  content.subtitle = a.subtitle;
  content.viewer_href = a.viewer;
  for (const auto& path : a.metrics)
    content.metrics[section_name(content.metrics, path)] = read_metrics(path);
  for (const auto& path : a.errors) content.error_charts.push_back(read_error_csv(path));
  if (!a.model.empty()) {
    content.models.push_back(pictures_of(a, picture_options(a)));
  }
  for (std::size_t i = 0; i < a.stills.size(); ++i) {
    std::string caption =
        a.captions.empty() ? fs::path(a.stills[i]).stem().string() : a.captions[i];
    content.stills.push_back({a.stills[i], caption});
  }
  if (!a.viewer.empty() && !fs::exists(fs::path(a.out).parent_path() / a.viewer))
    warn(
        fmt::format("the viewer page '{}' is not beside the report (yet); the link will be broken "
                    "until it is",
                    a.viewer));
  write_report(a.out, content);
  if (a.json) {
    nlohmann::json models = nlohmann::json::array();
    for (const auto& m : content.models)
      models.push_back({{"label", m.label},
                        {"states", m.states},
                        {"dims", m.dims},
                        {"kept_energy", m.kept_energy},
                        {"points", m.points.size()},
                        {"frames", m.frames_total},
                        {"transitions_drawn", m.transitions.size()}});
    print_json({{"out", a.out},
                {"bytes", fs::file_size(a.out)},
                {"charts", report_chart_count(content)},
                {"error_charts", content.error_charts.size()},
                {"metric_tables", content.metrics.size()},
                {"models", models},
                {"stills", content.stills.size()},
                {"viewer", a.viewer}});
    return;
  }
  fmt::print("{}: report with {} charts, {} stills ({} bytes)\n", a.out,
             report_chart_count(content), content.stills.size(), fs::file_size(a.out));
}

void setup(CLI::App& root) {
  auto a = std::make_shared<ReportArgs>();
  auto* command = root.add_subcommand(
      "report",
      "Write one self-contained HTML report: metrics, error charts, the model pictures of the "
      "thesis (PCA plane with state ellipses and transitions, eigen-energy, transition matrix), "
      "stills and the viewer");
  command->add_option("--out", a->out, "the HTML page to write")->required();
  command->add_option("--model", a->model,
                      "model file (duet train hmm, or train dual: person A's side) to draw");
  command->add_option("--input", a->inputs,
                      "motion files whose frames are drawn in the model's PCA plane, coloured "
                      "by Viterbi state");
  add_first_frame_flags(command, a->first, "every --input");
  command->add_option("--metrics", a->metrics,
                      "JSON files of headline metrics (e.g. the --json output of eval commands); "
                      "one section each, named by the file");
  command->add_option("--errors", a->errors,
                      "CSV files with a header and one column per series (eval respond/track "
                      "--plot write them); one chart each");
  command->add_option("--stills", a->stills, "PNG or JPEG stills for the gallery (embedded)");
  command->add_option("--captions", a->captions, "one caption per still (default: file name)");
  command->add_option("--viewer", a->viewer,
                      "relative path of the viewer page (duet view) to link and show inline");
  command->add_option("--title", a->title, "page title")->capture_default_str();
  command->add_option("--subtitle", a->subtitle, "a line under the title");
  command->add_option("--sigma", a->sigma, "state ellipses at this many standard deviations")
      ->capture_default_str();
  command
      ->add_option("--min-transition", a->min_transition,
                   "draw the transitions with probability above this")
      ->capture_default_str();
  command->add_flag("--json", a->json, "print a JSON summary on standard output");
  add_motion_read_flags(command, a->read);
  command->callback([a] { run(*a); });
}

}  // namespace

DUET_REGISTER_COMMAND(85, report, setup);

}  // namespace duet::cli
