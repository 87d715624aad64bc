#include "duet/io/mot_truth.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/text_table.hpp"

namespace duet {

namespace {

constexpr std::string_view kLayout = "frame,id,bb_left,bb_top,bb_width,bb_height,flag,x,y,z";

// A whole number in [min_value, 1e12], written as an integer or as a float with no fraction
// ("12" or "12.0": MOTChallenge tools write both).
bool parse_whole(std::string_view field, double min_value, long& value) {
  double v = 0.0;
  if (!text_table::parse_double(field, v) || v != std::floor(v) || v < min_value || v > 1e12)
    return false;
  value = static_cast<long>(v);
  return true;
}

}  // namespace

std::vector<long> MotTruth::person_ids() const {
  std::set<long> ids;
  for (const MotBox& b : boxes) ids.insert(b.id);
  return {ids.begin(), ids.end()};
}

std::vector<MotBox> MotTruth::boxes_of(long id) const {
  std::vector<MotBox> out;
  for (const MotBox& b : boxes)
    if (b.id == id) out.push_back(b);
  std::sort(out.begin(), out.end(),
            [](const MotBox& a, const MotBox& b) { return a.frame < b.frame; });
  return out;
}

MotTruth parse_mot_truth(std::string_view text, const std::string& source_name) {
  MotTruth out;
  std::map<std::pair<long, long>, std::int64_t> seen;  // (frame, id) → line
  for (const text_table::Line& line : text_table::split_lines(text)) {
    if (text_table::trim(line.text).empty()) continue;
    const auto fail = [&](const std::string& expected) {
      throw ParseError(source_name, FileLocation::at_line(line.number), expected);
    };
    const std::vector<std::string_view> f = text_table::split_fields(line.text, ',');
    if (f.size() != 10)
      fail(fmt::format("expected 10 comma-separated fields ({}), got {}", kLayout, f.size()));
    MotBox b;
    b.line = line.number;
    if (!parse_whole(f[0], 1, b.frame))
      fail(fmt::format("expected a frame number ≥ 1 (1-based) in field 1, got '{}'", f[0]));
    if (!parse_whole(f[1], 0, b.id))
      fail(fmt::format("expected a person id ≥ 0 in field 2, got '{}'", f[1]));
    double* box[] = {&b.left_px, &b.top_px, &b.width_px, &b.height_px};
    static constexpr const char* kBoxNames[] = {"bb_left", "bb_top", "bb_width", "bb_height"};
    for (int i = 0; i < 4; ++i)
      if (!text_table::parse_double(f[static_cast<std::size_t>(2 + i)], *box[i]))
        fail(fmt::format("expected a finite number for {} in field {}, got '{}'", kBoxNames[i],
                         3 + i, f[static_cast<std::size_t>(2 + i)]));
    if (!(b.width_px > 0.0 && b.height_px > 0.0))
      fail(fmt::format("expected a box of positive size, got {} × {} px", b.width_px, b.height_px));
    long flag = -1;
    if (!parse_whole(f[6], 0, flag) || flag > 1)
      fail(fmt::format("expected the flag 0 (ignore) or 1 in field 7, got '{}'", f[6]));
    b.ignore = flag == 0;
    double* place[] = {&b.x, &b.y, &b.z};
    static constexpr const char* kPlaceNames[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i)
      if (!text_table::parse_double(f[static_cast<std::size_t>(7 + i)], *place[i]))
        fail(fmt::format("expected a finite number for {} in field {}, got '{}'", kPlaceNames[i],
                         8 + i, f[static_cast<std::size_t>(7 + i)]));
    const auto [at, fresh] = seen.emplace(std::make_pair(b.frame, b.id), line.number);
    if (!fresh)
      fail(
          fmt::format("expected each person once a frame; person {} in frame {} is also on line {}",
                      b.id, b.frame, at->second));
    out.boxes.push_back(b);
  }
  if (out.boxes.empty())
    throw ParseError(source_name, FileLocation::nowhere(),
                     fmt::format("expected lines of {}, got no boxes", kLayout));
  return out;
}

MotSequenceInfo parse_mot_sequence_info(std::string_view text, const std::string& source_name) {
  MotSequenceInfo out;
  for (const text_table::Line& line : text_table::split_lines(text)) {
    std::string_view s = text_table::trim(line.text);
    if (s.starts_with("\xEF\xBB\xBF")) s = text_table::trim(s.substr(3));  // a byte-order mark
    if (s.empty() || s.front() == ';' || s.front() == '#') continue;
    const auto fail = [&](const std::string& expected) {
      throw ParseError(source_name, FileLocation::at_line(line.number), expected);
    };
    if (s.front() == '[') {
      if (s.back() != ']') fail(fmt::format("expected a [section] header, got '{}'", s));
      continue;
    }
    const std::size_t eq = s.find('=');
    if (eq == std::string_view::npos || text_table::trim(s.substr(0, eq)).empty())
      fail(fmt::format("expected key=value, got '{}'", s));
    const std::string_view key = text_table::trim(s.substr(0, eq));
    const std::string_view value = text_table::trim(s.substr(eq + 1));
    if (key == "frameRate") {
      double fps = 0.0;
      if (!text_table::parse_double(value, fps) || !(fps > 0.0))
        fail(fmt::format("expected frameRate > 0 (frames/s), got '{}'", value));
      out.frame_rate = fps;
    } else if (key == "seqLength" || key == "imWidth" || key == "imHeight") {
      long n = 0;
      if (!parse_whole(value, 1, n) || n > (1L << 30))
        fail(fmt::format("expected {} a whole number ≥ 1, got '{}'", key, value));
      if (key == "seqLength") out.length = n;
      if (key == "imWidth") out.width = static_cast<int>(n);
      if (key == "imHeight") out.height = static_cast<int>(n);
    }
  }
  return out;
}

MotTruth read_mot_truth(const std::filesystem::path& path) {
  MotTruth truth = parse_mot_truth(text_table::read_file(path), path.string());
  const std::filesystem::path folder = path.parent_path();
  for (const std::filesystem::path& info :
       {folder / "seqinfo.ini", folder.parent_path() / "seqinfo.ini"}) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(info, ec)) continue;
    truth.fps = parse_mot_sequence_info(text_table::read_file(info), info.string()).frame_rate;
    break;
  }
  return truth;
}

}  // namespace duet
