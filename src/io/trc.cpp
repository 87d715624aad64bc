#include "duet/io/trc.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/text_table.hpp"

namespace duet {
namespace {

struct Fields {
  std::vector<std::string> values;
  std::size_t raw_count = 0;  ///< fields before trailing empty ones were dropped
  bool quoted = false;
};

/// Splits one line on `delimiter`, honouring double quotes ("" inside quotes is a quote), as a
/// spreadsheet writes them. Spaces around a field are dropped.
Fields split(std::string_view line, char delimiter) {
  Fields out;
  std::string field;
  bool in_quotes = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (in_quotes) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        in_quotes = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      in_quotes = true;
      out.quoted = true;
    } else if (c == delimiter) {
      out.values.push_back(field);
      field.clear();
    } else {
      field += c;
    }
  }
  out.values.push_back(field);
  out.raw_count = out.values.size();
  for (auto& v : out.values) {
    const auto a = v.find_first_not_of(" \t");
    v = a == std::string::npos ? std::string() : v.substr(a, v.find_last_not_of(" \t") - a + 1);
  }
  // Trailing empty fields carry nothing (tools pad header lines and spreadsheets pad rows).
  while (out.values.size() > 1 && out.values.back().empty()) out.values.pop_back();
  if (out.values.size() == 1 && out.values[0].empty()) out.values.clear();
  return out;
}

std::optional<double> to_number(std::string_view s) { return text_table::finite_number(s); }

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

MotionClip parse_trc(std::string_view text, const std::string& source_name,
                     const ReadOptions& options, std::vector<std::string>& warnings) {
  auto fail = [&](std::int64_t line, const std::string& expected, bool lenient = false) {
    throw ParseError(source_name, FileLocation{line, std::nullopt}, expected, lenient);
  };
  // The first of what strict mode refuses but lenient mode reads, with its line.
  std::optional<std::pair<std::int64_t, std::string>> lenient_issue;
  std::set<std::string> reported;
  auto issue = [&](std::int64_t line, const std::string& what) {
    if (!lenient_issue) lenient_issue.emplace(line, what);
    if (options.lenient && reported.insert(what).second) {
      warnings.push_back(fmt::format("{}:{}: {}", source_name, line, what));
    }
  };

  std::vector<std::string_view> lines;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    pos = end + 1;
  }
  if (lines.empty() || lines[0].substr(0, 12) != "PathFileType") {
    fail(1, "expected a TRC file starting with 'PathFileType'");
  }
  const bool has_tab = lines[0].find('\t') != std::string_view::npos;
  const char delimiter = has_tab ? '\t' : ',';
  if (!has_tab) {
    if (lines[0].find(',') == std::string_view::npos) fail(1, "expected tab-separated fields");
    issue(1, "fields separated by commas instead of tabs (a spreadsheet re-save?)");
  }
  auto fields_of = [&](std::size_t index) {
    Fields f = split(lines[index], delimiter);
    if (f.quoted)
      issue(static_cast<std::int64_t>(index + 1), "quoted fields (a spreadsheet re-save?)");
    return f;
  };
  if (lines.size() < 5)
    fail(static_cast<std::int64_t>(lines.size()),
         "expected 5 header lines (PathFileType, the header names and values, the marker names, X1 "
         "Y1 Z1 …)");

  const auto keys = fields_of(1).values;
  const auto values = fields_of(2).values;
  auto header_value = [&](const std::string& key) -> std::string {
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (lower(keys[i]) == lower(key)) return i < values.size() ? values[i] : std::string();
    }
    fail(2, fmt::format("expected a '{}' field in the header", key));
    return std::string();
  };
  auto header_number = [&](const std::string& key) {
    const auto v = to_number(header_value(key));
    if (!v) fail(3, fmt::format("expected a number for {}, found '{}'", key, header_value(key)));
    return v.value_or(0.0);
  };
  const double fps = header_number("DataRate");
  if (!(fps > 0.0)) fail(3, fmt::format("expected a positive DataRate, found {}", fps));
  const double declared_frames = header_number("NumFrames");
  const double declared_markers = header_number("NumMarkers");
  if (declared_markers < 0 || declared_markers != std::floor(declared_markers) ||
      declared_markers > 1e6) {
    fail(3, fmt::format("expected a whole NumMarkers, found {}", declared_markers));
  }
  const auto markers = static_cast<std::size_t>(declared_markers);
  const std::string units = lower(header_value("Units"));
  double mm = 1.0;
  if (units == "mm") {
    mm = 1.0;
  } else if (units == "cm") {
    mm = 10.0;
  } else if (units == "m") {
    mm = 1000.0;
  } else if (units.empty() && options.mm_per_unit) {
    mm = *options.mm_per_unit;
  } else {
    fail(3, fmt::format("expected Units mm, cm or m, found '{}'", header_value("Units")));
  }

  const auto names_line = fields_of(3).values;
  MotionClip clip;
  clip.fps = fps;
  for (std::size_t m = 0; m < markers; ++m) {
    const std::size_t column = 2 + 3 * m;
    if (column >= names_line.size() || names_line[column].empty()) {
      fail(
          4,
          fmt::format(
              "expected {} marker names (every third column from the third), found name {} missing",
              markers, m + 1));
    }
    clip.point_names.push_back(names_line[column]);
  }
  // Cortex and EVa RealTime write repeated names; the columns still say which is which.
  const auto repeated = make_point_names_unique(clip.point_names);
  if (!repeated.empty()) {
    warnings.push_back(fmt::format("{}:4: marker names repeated, later ones renamed: {}",
                                   source_name, fmt::join(repeated, "; ")));
  }
  const std::size_t width = 2 + 3 * markers;
  if (names_line.size() > width)
    fail(4,
         fmt::format("expected {} marker names as NumMarkers says, found more columns", markers));
  fields_of(4);  // X1 Y1 Z1 … carries no information beyond the names

  std::vector<double> data;
  std::size_t rows = 0;
  for (std::size_t index = 5; index < lines.size(); ++index) {
    const auto line = static_cast<std::int64_t>(index + 1);
    const Fields row = fields_of(index);
    const auto& fields = row.values;
    if (fields.empty()) continue;  // blank lines, or a spreadsheet's row of empty cells
    if (fields.size() > width)
      fail(line, fmt::format("expected {} fields (frame, time, 3 per marker), found {}", width,
                             fields.size()));
    if (!to_number(fields[0]))
      fail(line, fmt::format("expected a frame number, found '{}'", fields[0]));
    if (fields.size() < 2 || !to_number(fields[1]))
      fail(line, "expected a time in seconds in the second field");
    if (row.raw_count < width)
      issue(line, fmt::format(
                      "rows with fewer than {} fields (missing trailing coordinates read as gaps)",
                      width));
    for (std::size_t c = 2; c < width; ++c) {
      if (c >= fields.size() || fields[c].empty()) {
        data.push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      const auto v = to_number(fields[c]);
      if (!v)
        fail(line,
             fmt::format(
                 "expected a finite coordinate or an empty field (a gap) in column {}, found '{}'",
                 c + 1, fields[c]));
      data.push_back(*v * mm);
    }
    ++rows;
  }
  if (rows == 0) fail(static_cast<std::int64_t>(lines.size()), "expected at least one data row");
  if (declared_frames != static_cast<double>(rows)) {
    issue(3, fmt::format("NumFrames says {} but the file holds {} rows", declared_frames, rows));
  }
  if (lenient_issue && !options.lenient) fail(lenient_issue->first, lenient_issue->second, true);
  clip.positions_mm =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          data.data(), static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(3 * markers));
  return clip;
}

MotionClip read_trc(const std::filesystem::path& path, const ReadOptions& options,
                    std::vector<std::string>& warnings) {
  return parse_trc(text_table::read_file(path), path.string(), options, warnings);
}

std::string format_trc(const MotionClip& clip, const std::string& file_name) {
  validate(clip, "TRC output");
  std::string out;
  out += fmt::format("PathFileType\t4\t(X/Y/Z)\t{}\n", file_name);
  out +=
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNu"
      "mFrames\n";
  out += fmt::format("{:.6f}\t{:.6f}\t{}\t{}\tmm\t{:.6f}\t1\t{}\n", clip.fps, clip.fps,
                     clip.frames(), clip.points(), clip.fps, clip.frames());
  out += "Frame#\tTime";
  for (const auto& name : clip.point_names) out += fmt::format("\t{}\t\t", name);
  out += "\n\t";
  for (Eigen::Index p = 1; p <= clip.points(); ++p) out += fmt::format("\tX{0}\tY{0}\tZ{0}", p);
  out += "\n\n";
  for (Eigen::Index f = 0; f < clip.frames(); ++f) {
    out += fmt::format("{}\t{:.6f}", f + 1, static_cast<double>(f) / clip.fps);
    for (Eigen::Index c = 0; c < clip.positions_mm.cols(); ++c) {
      const double v = clip.positions_mm(f, c);
      out += '\t';
      if (std::isfinite(v)) out += fmt::format("{:.6f}", v);
    }
    out += '\n';
  }
  return out;
}

void write_trc(const std::filesystem::path& path, const MotionClip& clip) {
  const std::string text = format_trc(clip, path.filename().string());
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace duet
