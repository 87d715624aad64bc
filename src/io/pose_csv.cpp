#include "duet/io/pose_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"
#include "duet/io/text_table.hpp"

namespace duet {

namespace {

using text_table::Line;

// Rates written as f / fps come back as (n-1)/(t_last - t_0) up to rounding; snapping to a
// multiple of 1e-6 restores the written rate for every rate a user would choose.
double snap_rate(double fps) {
  double snapped = std::round(fps * 1e6) / 1e6;
  return std::abs(snapped - fps) <= 1e-9 * fps ? snapped : fps;
}

std::vector<std::string> parse_header(const Line& line, const std::string& source) {
  auto fields = text_table::split_fields(line.text, ',');
  auto fail = [&](const std::string& expected) {
    throw ParseError(source, {line.number, {}}, expected);
  };
  if (fields.size() < 2 || text_table::trim(fields[0]) != "frame" ||
      text_table::trim(fields[1]) != "time_s") {
    fail("expected a pose CSV header starting 'frame,time_s'");
  }
  if ((fields.size() - 2) % 3 != 0) {
    fail(fmt::format("expected 3 columns (_x, _y, _z) per point after frame,time_s, got {}",
                     fields.size() - 2));
  }
  std::vector<std::string> names;
  std::set<std::string> seen;
  static constexpr std::string_view kSuffix[3] = {"_x", "_y", "_z"};
  for (std::size_t c = 2; c < fields.size(); c += 3) {
    std::string name;
    for (int k = 0; k < 3; ++k) {
      std::string_view column = text_table::trim(fields[c + k]);
      if (column.size() <= 2 || column.substr(column.size() - 2) != kSuffix[k]) {
        fail(fmt::format("expected column {} to be '<point>{}', got '{}'", c + k + 1, kSuffix[k],
                         column));
      }
      std::string_view stem = column.substr(0, column.size() - 2);
      if (k == 0) {
        name = std::string(stem);
      } else if (stem != name) {
        fail(fmt::format("expected column {} to be '{}{}', got '{}'", c + k + 1, name, kSuffix[k],
                         column));
      }
    }
    if (!seen.insert(name).second)
      fail(fmt::format("point '{}' appears twice in the header", name));
    names.push_back(std::move(name));
  }
  return names;
}

}  // namespace

MotionClip parse_pose_csv(std::string_view text, const std::string& source_name,
                          const ReadOptions& options, std::vector<std::string>& warnings) {
  std::vector<Line> lines = text_table::split_lines(text);
  // Blank lines at the end are a file ending, not data; blank lines inside are errors below.
  while (!lines.empty() && text_table::trim(lines.back().text).empty()) lines.pop_back();
  if (lines.empty())
    throw ParseError(source_name, {1, {}}, "expected a pose CSV header, got an empty file");

  MotionClip clip;
  clip.point_names = parse_header(lines[0], source_name);
  const std::size_t columns = 2 + 3 * clip.point_names.size();
  const double scale = options.mm_per_unit.value_or(1.0);

  const std::size_t rows = lines.size() - 1;
  Eigen::MatrixXd positions(static_cast<Eigen::Index>(rows),
                            static_cast<Eigen::Index>(columns - 2));
  std::vector<double> times;
  times.reserve(rows);
  bool renumbered = false;
  Eigen::Index frame = 0;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const Line& line = lines[r];
    auto fields = text_table::split_fields(line.text, ',');
    const bool last = r + 1 == lines.size();
    if (fields.size() != columns) {
      const bool cut = last && fields.size() < columns;
      std::string expected = fmt::format("expected {} fields, got {}", columns, fields.size());
      if (cut && options.lenient) {
        warnings.push_back(fmt::format("{}:{}: dropped the cut-off last row ({})", source_name,
                                       line.number, expected));
        break;
      }
      throw ParseError(source_name, {line.number, {}}, expected, cut);
    }
    double number = 0.0;
    if (!text_table::parse_double(fields[0], number) || number != std::floor(number)) {
      throw ParseError(source_name, {line.number, {}},
                       fmt::format("expected an integer frame number, got '{}'", fields[0]));
    }
    if (number != static_cast<double>(frame)) {
      if (!options.lenient) {
        throw ParseError(source_name, {line.number, {}},
                         fmt::format("expected frame number {}, got '{}'", frame, fields[0]), true);
      }
      renumbered = true;
    }
    double time = 0.0;
    if (!text_table::parse_double(fields[1], time)) {
      throw ParseError(source_name, {line.number, {}},
                       fmt::format("expected a finite time in seconds, got '{}'", fields[1]));
    }
    if (!times.empty() && !(time > times.back())) {
      throw ParseError(
          source_name, {line.number, {}},
          fmt::format("expected time_s to increase, got {} after {}", time, times.back()));
    }
    times.push_back(time);
    for (std::size_t c = 2; c < columns; ++c) {
      double value = 0.0;
      if (text_table::is_missing(fields[c])) {
        value = std::numeric_limits<double>::quiet_NaN();
      } else if (text_table::parse_double(fields[c], value)) {
        value *= scale;
      } else {
        throw ParseError(source_name, {line.number, {}},
                         fmt::format("expected a finite number or nan in column {}, got '{}'",
                                     c + 1, fields[c]));
      }
      positions(frame, static_cast<Eigen::Index>(c - 2)) = value;
    }
    ++frame;
  }
  if (renumbered) {
    warnings.push_back(fmt::format(
        "{}: frame numbers were not 0, 1, 2, …; renumbered in file order", source_name));
  }
  clip.positions_mm = positions.topRows(frame);
  if (frame >= 2) {
    double span = times.back() - times.front();
    clip.fps = snap_rate(static_cast<double>(frame - 1) / span);
    if (!std::isfinite(clip.fps) || clip.fps <= 0.0) {
      throw ParseError(
          source_name, {lines[1].number, {}},
          fmt::format("expected times giving a finite frame rate, got a span of {} s", span));
    }
  } else {
    clip.fps = 30.0;
    warnings.push_back(
        fmt::format("{}: fewer than two frames, frame rate unknown; 30 fps assumed", source_name));
  }
  return clip;
}

MotionClip read_pose_csv(const std::filesystem::path& path, const ReadOptions& options,
                         std::vector<std::string>& warnings) {
  return parse_pose_csv(text_table::read_file(path), path.string(), options, warnings);
}

std::string format_pose_csv_header(const std::vector<std::string>& point_names) {
  std::string header = "frame,time_s";
  for (const auto& name : point_names) {
    fmt::format_to(std::back_inserter(header), ",{0}_x,{0}_y,{0}_z", name);
  }
  header += '\n';
  return header;
}

std::string format_pose_csv_row(Eigen::Index frame, double time_s,
                                const Eigen::Ref<const Eigen::VectorXd>& pose) {
  std::string row = fmt::format("{},{}", frame, time_s);
  // fmt's "{}" is the shortest representation that reads back to the same double.
  for (Eigen::Index i = 0; i < pose.size(); ++i)
    fmt::format_to(std::back_inserter(row), ",{}", pose[i]);
  row += '\n';
  return row;
}

std::string format_pose_csv(const MotionClip& clip) {
  validate(clip, "pose CSV output");
  std::string text = format_pose_csv_header(clip.point_names);
  for (Eigen::Index f = 0; f < clip.frames(); ++f) {
    text += format_pose_csv_row(f, static_cast<double>(f) / clip.fps,
                                clip.positions_mm.row(f).transpose());
  }
  return text;
}

void write_pose_csv(const std::filesystem::path& path, const MotionClip& clip) {
  std::string text = format_pose_csv(clip);
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace duet
