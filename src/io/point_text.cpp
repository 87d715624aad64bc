#include "duet/io/point_text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <set>

#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/text_table.hpp"

namespace duet {
namespace {

enum class ColumnKind { Dt, Time, Count, Skip, Point, Rest };
struct Column {
  ColumnKind kind;
  std::string name;  // for Point
};

struct Layout {
  std::vector<Column> columns;
  std::size_t fixed_fields = 0;  // fields of every column except xyz*
  std::size_t named_points = 0;
  bool has_rest = false;
  bool has_count = false;
  bool has_time = false;
};

Layout parse_spec(const std::string& spec) {
  Layout layout;
  std::vector<std::string> problems;
  auto tokens = text_table::split_fields(spec, ' ');
  if (tokens.empty()) problems.push_back("it is empty");
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    std::string_view token = tokens[i];
    Column column{ColumnKind::Skip, {}};
    if (token == "dt" || token == "t") {
      if (layout.has_time) problems.push_back("more than one of 'dt' and 't'");
      layout.has_time = true;
      column.kind = token == "dt" ? ColumnKind::Dt : ColumnKind::Time;
    } else if (token == "n") {
      if (layout.has_count) problems.push_back("'n' given twice");
      layout.has_count = true;
      column.kind = ColumnKind::Count;
    } else if (token == "skip") {
      column.kind = ColumnKind::Skip;
    } else if (token == "xyz*") {
      if (i + 1 != tokens.size()) problems.push_back("'xyz*' must be the last token");
      layout.has_rest = true;
      column.kind = ColumnKind::Rest;
    } else if (token.substr(0, 4) == "xyz:" && token.size() > 4) {
      column.kind = ColumnKind::Point;
      column.name = std::string(token.substr(4));
      ++layout.named_points;
    } else {
      problems.push_back(fmt::format("unknown token '{}'", token));
    }
    if (column.kind != ColumnKind::Rest)
      layout.fixed_fields += column.kind == ColumnKind::Point ? 3 : 1;
    layout.columns.push_back(std::move(column));
  }
  if (layout.named_points == 0 && !layout.has_rest)
    problems.push_back("no point columns (xyz* or xyz:NAME)");
  if (!problems.empty()) {
    std::string message = fmt::format("column spec '{}': ", spec);
    for (std::size_t i = 0; i < problems.size(); ++i) message += (i ? "; " : "") + problems[i];
    message += " (tokens: dt, t, n, skip, xyz:NAME, xyz*)";
    throw InvalidArgument(message);
  }
  return layout;
}

double median(std::vector<double> values) {
  auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  double upper = *middle;
  if (values.size() % 2 == 1) return upper;
  double lower = *std::max_element(values.begin(), middle);
  return 0.5 * (lower + upper);
}

}  // namespace

MotionClip parse_point_text(std::string_view text, const std::string& source_name,
                            const std::string& spec, const std::vector<std::string>& point_names,
                            const ReadOptions& options, std::vector<std::string>& warnings) {
  const Layout layout = parse_spec(spec);
  std::vector<text_table::Line> lines;
  for (const auto& line : text_table::split_lines(text)) {
    auto fields = text_table::split_fields(line.text, ' ');
    if (fields.empty() || fields.front().front() == '#') continue;
    lines.push_back(line);
  }
  if (lines.empty()) throw ParseError(source_name, {1, {}}, "expected lines of numbers, got none");

  auto fail = [&](std::int64_t line, const std::string& expected, bool lenient_could_read = false) {
    throw ParseError(source_name, {line, {}}, expected, lenient_could_read);
  };
  auto integer_field = [&](std::int64_t line, std::string_view field) {
    double value = 0.0;
    if (!text_table::parse_double(field, value) || value != std::floor(value) || value < 0 ||
        value > 1e6) {
      fail(line, fmt::format("expected a point count, got '{}'", field));
    }
    return static_cast<std::size_t>(value);
  };

  // The first line fixes the number of xyz* points (from its n, or from its field count).
  std::size_t rest_points = 0;
  {
    const auto& first = lines.front();
    auto fields = text_table::split_fields(first.text, ' ');
    if (layout.has_count) {
      std::size_t count_index = 0;
      while (layout.columns[count_index].kind != ColumnKind::Count) ++count_index;
      // Fields before n are single except xyz:NAME, which spans three.
      std::size_t field_index = 0;
      for (std::size_t c = 0; c < count_index; ++c) {
        field_index += layout.columns[c].kind == ColumnKind::Point ? 3 : 1;
      }
      if (field_index >= fields.size()) {
        fail(first.number,
             fmt::format("expected at least {} fields, got {}", field_index + 1, fields.size()));
      }
      std::size_t n = integer_field(first.number, fields[field_index]);
      if (n < layout.named_points || (!layout.has_rest && n != layout.named_points)) {
        fail(first.number, fmt::format("expected n = {} points from the column spec, got {}",
                                       layout.named_points, n));
      }
      rest_points = n - layout.named_points;
      // Check the first line against its own n before sizing anything by n: a count of a
      // million on a short line must not allocate a million points.
      if (fields.size() != layout.fixed_fields + 3 * rest_points) {
        fail(first.number,
             fmt::format("expected {} fields for n = {}, got {}",
                         layout.fixed_fields + 3 * rest_points, n, fields.size()),
             false);
      }
    } else if (layout.has_rest) {
      if (fields.size() < layout.fixed_fields || (fields.size() - layout.fixed_fields) % 3 != 0) {
        fail(first.number, fmt::format("expected {} fields plus x y z triples, got {} fields",
                                       layout.fixed_fields, fields.size()));
      }
      rest_points = (fields.size() - layout.fixed_fields) / 3;
    }
  }
  const std::size_t expected_fields = layout.fixed_fields + 3 * rest_points;
  const std::size_t total_points = layout.named_points + rest_points;

  MotionClip clip;
  for (const auto& column : layout.columns) {
    if (column.kind == ColumnKind::Point) clip.point_names.push_back(column.name);
  }
  if (layout.has_rest) {
    if (!point_names.empty() && point_names.size() != rest_points) {
      throw InvalidArgument(fmt::format("{}: {} point names given for {} points on each line",
                                        source_name, point_names.size(), rest_points));
    }
    for (std::size_t p = 0; p < rest_points; ++p) {
      clip.point_names.push_back(point_names.empty() ? fmt::format("p{}", p + 1) : point_names[p]);
    }
  }
  {
    std::set<std::string> seen;
    for (const auto& name : clip.point_names) {
      if (!seen.insert(name).second) {
        throw InvalidArgument(fmt::format("{}: point name '{}' given twice", source_name, name));
      }
    }
  }

  const double scale = options.mm_per_unit.value_or(1.0);
  Eigen::MatrixXd positions(static_cast<Eigen::Index>(lines.size()),
                            static_cast<Eigen::Index>(3 * total_points));
  std::vector<double> intervals;
  std::optional<double> previous_time;
  Eigen::Index frame = 0;
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const auto& line = lines[l];
    auto fields = text_table::split_fields(line.text, ' ');
    if (fields.size() != expected_fields) {
      const bool cut = l + 1 == lines.size() && fields.size() < expected_fields;
      std::string expected =
          fmt::format("expected {} fields, got {}", expected_fields, fields.size());
      if (cut && options.lenient) {
        warnings.push_back(fmt::format("{}:{}: dropped the cut-off last line ({})", source_name,
                                       line.number, expected));
        break;
      }
      fail(line.number, cut ? expected + " (the line is cut off)" : expected, cut);
    }
    std::size_t f = 0;
    Eigen::Index coordinate = 0;
    auto read_coordinate = [&](std::string_view field) {
      double value = 0.0;
      if (text_table::is_missing(field)) {
        value = std::numeric_limits<double>::quiet_NaN();
      } else if (text_table::parse_double(field, value)) {
        value *= scale;
      } else {
        fail(line.number, fmt::format("expected a finite coordinate or nan in field {}, got '{}'",
                                      f + 1, field));
      }
      positions(frame, coordinate++) = value;
      ++f;
    };
    for (const auto& column : layout.columns) {
      switch (column.kind) {
        case ColumnKind::Dt:
        case ColumnKind::Time: {
          double value = 0.0;
          if (!text_table::parse_double(fields[f], value)) {
            fail(line.number, fmt::format("expected a finite time in seconds in field {}, got '{}'",
                                          f + 1, fields[f]));
          }
          if (column.kind == ColumnKind::Dt) {
            if (!(value > 0.0)) {
              fail(line.number,
                   fmt::format("expected a positive dt in field {}, got {}", f + 1, value));
            }
            intervals.push_back(value);
          } else {
            if (previous_time && !(value > *previous_time)) {
              fail(line.number, fmt::format("expected the time to increase, got {} after {}", value,
                                            *previous_time));
            }
            if (previous_time) intervals.push_back(value - *previous_time);
            previous_time = value;
          }
          ++f;
          break;
        }
        case ColumnKind::Count: {
          std::size_t n = integer_field(line.number, fields[f]);
          if (n != total_points) {
            fail(line.number, fmt::format("expected n = {} points, got {}", total_points, n));
          }
          ++f;
          break;
        }
        case ColumnKind::Skip:
          ++f;
          break;
        case ColumnKind::Point:
          for (int k = 0; k < 3; ++k) read_coordinate(fields[f]);
          break;
        case ColumnKind::Rest:
          for (std::size_t k = 0; k < 3 * rest_points; ++k) read_coordinate(fields[f]);
          break;
      }
    }
    ++frame;
  }
  clip.positions_mm = positions.topRows(frame);

  if (!layout.has_time) {
    clip.fps = 30.0;
    warnings.push_back(fmt::format("{}: no time column in the spec; 30 fps assumed", source_name));
  } else if (intervals.empty()) {
    clip.fps = 30.0;
    warnings.push_back(
        fmt::format("{}: one frame, frame rate unknown; 30 fps assumed", source_name));
  } else {
    const double interval = median(intervals);
    clip.fps = 1.0 / interval;
    auto [low, high] = std::minmax_element(intervals.begin(), intervals.end());
    if ((*high - *low) > 0.01 * interval) {
      warnings.push_back(fmt::format(
          "{}: frame intervals vary from {:.1f} to {:.1f} ms; the clip assumes the median, "
          "{:.3f} ms ({:.3f} fps)",
          source_name, *low * 1e3, *high * 1e3, interval * 1e3, clip.fps));
    }
  }
  return clip;
}

MotionClip read_point_text(const std::filesystem::path& path,
                           const std::vector<std::string>& point_names, const ReadOptions& options,
                           std::vector<std::string>& warnings) {
  std::string spec = options.column_spec.value_or(std::string(kDefaultPointTextSpec));
  return parse_point_text(text_table::read_file(path), path.string(), spec, point_names, options,
                          warnings);
}

}  // namespace duet
