// The browser viewer page (docs/cli.md §Pages): the scene as the JSON web/src/viewer.js reads,
// inlined with the viewer bundle into one HTML file (write_web_page).
#include "viewer_page.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string_view>

#include "duet/body/body_model.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/text_table.hpp"
#include "web_assets.hpp"

namespace duet::cli {

namespace {

constexpr std::size_t kMaxPeople = 8;
constexpr std::array<const char*, kMaxPeople> kDefaultColours = {
    "#2f6fd0", "#e07a2f", "#2a9d8f", "#9b5de5", "#d1495b", "#6c757d", "#b5838d", "#3d405b"};

bool is_hex_colour(const std::string& text) {
  return text.size() == 7 && text[0] == '#' &&
         std::all_of(text.begin() + 1, text.end(),
                     [](unsigned char c) { return std::isxdigit(c) != 0; });
}

// A number rounded to 1/`per_unit` in its shortest form (fmt prints the shortest text that
// reads back to the same double), or null. Dividing the rounded integer (rather than
// multiplying by 0.1) gives the double nearest to the decimal, so 904.4 prints as "904.4", not
// "904.4000000000001". -0 becomes 0 so the text stays short.
void append_number(std::string& out, double value, double per_unit) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  double rounded = std::round(value * per_unit) / per_unit;
  if (rounded == 0.0) rounded = 0.0;
  fmt::format_to(std::back_inserter(out), "{}", rounded);
}

std::string json_string(const std::string& text) { return nlohmann::json(text).dump(); }

}  // namespace

std::vector<std::array<int, 2>> viewer_bones(const MotionClip& clip, const Skeleton* skeleton) {
  std::vector<std::array<int, 2>> bones;
  const auto& vertex_names = body_vertex_names();
  const bool all_vertices =
      clip.points() > 0 &&
      std::all_of(clip.point_names.begin(), clip.point_names.end(), [&](const std::string& n) {
        return std::find(vertex_names.begin(), vertex_names.end(), n) != vertex_names.end();
      });
  if (all_vertices) {
    for (const BodySegment& segment : body_segments()) {
      const auto from = clip.index_of(std::string(vertex_names[static_cast<int>(segment.from)]));
      const auto to = clip.index_of(std::string(vertex_names[static_cast<int>(segment.to)]));
      if (from >= 0 && to >= 0) bones.push_back({static_cast<int>(from), static_cast<int>(to)});
    }
    // The model's lower-torso cone is wide enough to join the hips; a stick is not, so the
    // viewer adds a hip line (docs/body.md §Segments), or the legs would float beside the pelvis.
    const auto left_hip = clip.index_of("left_hip");
    const auto right_hip = clip.index_of("right_hip");
    if (left_hip >= 0 && right_hip >= 0)
      bones.push_back({static_cast<int>(left_hip), static_cast<int>(right_hip)});
    return bones;
  }
  if (skeleton != nullptr) {
    for (const Joint& joint : skeleton->joints) {
      if (joint.parent < 0) continue;
      const auto child = clip.index_of(joint.name);
      const auto parent = clip.index_of(skeleton->joints[joint.parent].name);
      if (child >= 0 && parent >= 0 && child != parent)
        bones.push_back({static_cast<int>(parent), static_cast<int>(child)});
    }
    return bones;
  }
  // hhi's 8 upper-body joints (as the point-text reader names them) have no skeleton in the
  // file; their links are the obvious ones (side 3 is one arm, side 4 the other).
  static constexpr std::array<std::array<const char*, 2>, 7> hhi_links = {
      {{"torso", "head"},
       {"torso", "shoulder_3"},
       {"torso", "shoulder_4"},
       {"shoulder_3", "elbow_5"},
       {"elbow_5", "hand_7"},
       {"shoulder_4", "elbow_6"},
       {"elbow_6", "hand_8"}}};
  static const std::array<std::string, 8> hhi_names = {
      "torso", "head", "shoulder_3", "shoulder_4", "elbow_5", "elbow_6", "hand_7", "hand_8"};
  const bool all_hhi =
      clip.points() > 0 &&
      std::all_of(clip.point_names.begin(), clip.point_names.end(), [&](const std::string& n) {
        return std::find(hhi_names.begin(), hhi_names.end(), n) != hhi_names.end();
      });
  if (!all_hhi) return bones;
  for (const auto& [from, to] : hhi_links) {
    const auto i = clip.index_of(from);
    const auto j = clip.index_of(to);
    if (i >= 0 && j >= 0) bones.push_back({static_cast<int>(i), static_cast<int>(j)});
  }
  return bones;
}

std::string viewer_data_json(const ViewerScene& scene, ViewerPageSummary* summary) {
  std::vector<std::string> problems;
  if (scene.people.empty()) problems.push_back("the viewer needs at least one person");
  if (scene.people.size() > kMaxPeople)
    problems.push_back(
        fmt::format("the viewer shows at most {} people, got {}", kMaxPeople, scene.people.size()));
  if (!(scene.fps >= 0.0) || !std::isfinite(scene.fps))
    problems.push_back(fmt::format("the playback rate must be > 0 fps, got {}", scene.fps));
  for (std::size_t k = 0; k < scene.people.size(); ++k) {
    const ViewerPerson& person = scene.people[k];
    if (person.clip.frames() == 0) problems.push_back(fmt::format("{} has no frames", person.name));
    if (!person.colour.empty() && !is_hex_colour(person.colour))
      problems.push_back(
          fmt::format("the colour of {} must be #rrggbb, got '{}'", person.name, person.colour));
  }
  if (!problems.empty())
    throw InvalidArgument(fmt::format("viewer page: {}", fmt::join(problems, "; ")));

  ViewerPageSummary info;
  info.fps = scene.fps > 0.0 ? scene.fps : scene.people.front().clip.fps;
  std::vector<MotionClip> clips;
  for (const ViewerPerson& person : scene.people) {
    const MotionClip& clip = person.clip;
    validate(clip, person.name);
    if (std::abs(clip.fps - info.fps) > 1e-9 * info.fps) {
      clips.push_back(resample(clip, info.fps));
      info.notes.push_back(
          fmt::format("{} was resampled from {:g} to {:g} fps", person.name, clip.fps, info.fps));
    } else {
      clips.push_back(clip);
    }
  }
  info.frames = clips.front().frames();
  for (const MotionClip& clip : clips) info.frames = std::min(info.frames, clip.frames());
  const bool lengths_differ = std::any_of(
      clips.begin(), clips.end(), [&](const MotionClip& c) { return c.frames() != info.frames; });
  if (lengths_differ) {
    std::vector<std::string> counts;
    for (std::size_t k = 0; k < clips.size(); ++k)
      counts.push_back(fmt::format("{} {}", scene.people[k].name, clips[k].frames()));
    info.notes.push_back(
        fmt::format("the clips differ in length (frames: {}); the viewer plays "
                    "the first {}, the shorter",
                    fmt::join(counts, ", "), info.frames));
  }
  for (const ViewerSeries& series : scene.errors) {
    const auto n = static_cast<Eigen::Index>(series.values.size());
    if (n != info.frames)
      info.notes.push_back(fmt::format("the error curve '{}' has {} values for {} frames{}",
                                       series.name, n, info.frames,
                                       n > info.frames ? "; the rest is not shown" : ""));
  }

  std::string out;
  out.reserve(static_cast<std::size_t>(info.frames) * clips.size() * 20 * 3 * 8 + 4096);
  out += "{\"title\":" + json_string(scene.title);
  fmt::format_to(std::back_inserter(out), ",\"fps\":{},\"frames\":{}", info.fps, info.frames);
  if (!info.notes.empty()) {
    std::string note = info.notes.front();
    for (std::size_t i = 1; i < info.notes.size(); ++i) note += "; " + info.notes[i];
    out += ",\"note\":" + json_string(note);
  }
  out += ",\"people\":[";
  for (std::size_t k = 0; k < clips.size(); ++k) {
    const ViewerPerson& person = scene.people[k];
    const MotionClip& clip = clips[k];
    const auto bones = viewer_bones(clip, person.skeleton ? &*person.skeleton : nullptr);
    info.bones.push_back(bones.size());
    if (k > 0) out += ',';
    out += "{\"name\":" + json_string(person.name);
    out += ",\"colour\":" + json_string(person.colour.empty() ? kDefaultColours[k] : person.colour);
    out += ",\"points\":" + nlohmann::json(clip.point_names).dump();
    out += ",\"bones\":[";
    for (std::size_t b = 0; b < bones.size(); ++b)
      fmt::format_to(std::back_inserter(out), "{}[{},{}]", b > 0 ? "," : "", bones[b][0],
                     bones[b][1]);
    out += "],\"frames\":[";
    for (Eigen::Index f = 0; f < info.frames; ++f) {
      out += f > 0 ? ",[" : "[";
      for (Eigen::Index p = 0; p < clip.points(); ++p) {
        const Eigen::Vector3d v = clip.point(f, p);
        // A point with any coordinate missing is missing as a whole.
        const bool present = v.allFinite();
        for (int c = 0; c < 3; ++c) {
          if (p > 0 || c > 0) out += ',';
          append_number(out, present ? v[c] : std::nan(""), 10.0);
        }
      }
      out += ']';
    }
    out += "]}";
  }
  out += ']';
  if (!scene.errors.empty()) {
    out += ",\"errors\":{\"label\":" + json_string(scene.error_label) + ",\"series\":[";
    for (std::size_t s = 0; s < scene.errors.size(); ++s) {
      const ViewerSeries& series = scene.errors[s];
      out += s > 0 ? "," : "";
      out += "{\"name\":" + json_string(series.name) + ",\"values\":[";
      const auto n =
          std::min<Eigen::Index>(static_cast<Eigen::Index>(series.values.size()), info.frames);
      for (Eigen::Index f = 0; f < n; ++f) {
        if (f > 0) out += ',';
        append_number(out, series.values[static_cast<std::size_t>(f)], 100.0);
      }
      out += "]}";
    }
    out += "]}";
  }
  out += '}';
  if (summary) *summary = std::move(info);
  return out;
}

ViewerPageSummary write_viewer_page(const std::string& path, const ViewerScene& scene) {
  ViewerPageSummary summary;
  const std::string data = viewer_data_json(scene, &summary);
  // The viewer builds its own DOM and CSS (web/src/viewer/style.js); this keeps the page's
  // colours right before the script runs and says what to do without JavaScript.
  static constexpr std::string_view css =
      "html,body{margin:0;background:#eef1f5;color:#1f2a37;font-family:system-ui,sans-serif}";
  static constexpr std::string_view body =
      "<div id=\"duet-viewer\"></div>\n"
      "<noscript><p style=\"padding:16px\">The duet viewer needs JavaScript (and WebGL) to "
      "play the motion.</p></noscript>";
  write_web_page(path, scene.title, css, body, data, "viewer");
  std::error_code ignored;
  summary.bytes = std::filesystem::file_size(path, ignored);
  return summary;
}

std::vector<ViewerSeries> read_error_series_csv(const std::filesystem::path& path) {
  const std::string name = path.string();
  const std::string text = text_table::read_file(path);
  const auto lines = text_table::split_lines(text);
  std::size_t next = 0;
  while (next < lines.size() && lines[next].text.find_first_not_of(" \t") == std::string_view::npos)
    ++next;
  if (next == lines.size())
    throw ParseError(name, FileLocation::at_line(1),
                     "expected a header row naming the error series (e.g. "
                     "frame,standard_mm,windowed_mm), got an empty file");
  const text_table::Line header_line = lines[next++];
  const auto header = text_table::split_fields(header_line.text, ',');
  auto trimmed = [](std::string_view field) {
    const auto first = field.find_first_not_of(" \t");
    if (first == std::string_view::npos) return std::string();
    const auto last = field.find_last_not_of(" \t");
    return std::string(field.substr(first, last - first + 1));
  };
  std::string first = trimmed(header.front());
  std::transform(first.begin(), first.end(), first.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const std::size_t skip = first == "frame" ? 1 : 0;
  std::vector<ViewerSeries> series;
  for (std::size_t c = skip; c < header.size(); ++c) {
    std::string column = trimmed(header[c]);
    if (column.empty())
      throw ParseError(name, FileLocation::at_line(header_line.number),
                       fmt::format("expected a name for column {} of the header", c + 1));
    if (column.size() > 3 && column.compare(column.size() - 3, 3, "_mm") == 0)
      column.resize(column.size() - 3);
    series.push_back({column, {}});
  }
  if (series.empty())
    throw ParseError(name, FileLocation::at_line(header_line.number),
                     "expected at least one error column after 'frame' in the header");

  for (; next < lines.size(); ++next) {
    const text_table::Line& line = lines[next];
    if (line.text.find_first_not_of(" \t") == std::string_view::npos) continue;
    const auto fields = text_table::split_fields(line.text, ',');
    if (fields.size() != header.size())
      throw ParseError(name, FileLocation::at_line(line.number),
                       fmt::format("expected {} comma-separated fields as in the header, got {}",
                                   header.size(), fields.size()));
    const std::size_t row = series.front().values.size();
    if (skip == 1) {
      double frame = 0.0;
      if (!text_table::parse_double(fields[0], frame) || frame != static_cast<double>(row))
        throw ParseError(name, FileLocation::at_line(line.number),
                         fmt::format("expected frame number {} (rows are frames 0, 1, 2, … in "
                                     "order), got '{}'",
                                     row, trimmed(fields[0])));
    }
    for (std::size_t c = skip; c < fields.size(); ++c) {
      double value = std::nan("");
      if (!text_table::is_missing(fields[c]) && !text_table::parse_double(fields[c], value))
        throw ParseError(name, FileLocation::at_line(line.number),
                         fmt::format("expected a number (or nan) in column {} ('{}'), got '{}'",
                                     c + 1, trimmed(header[c]), trimmed(fields[c])));
      series[c - skip].values.push_back(value);
    }
  }
  if (series.front().values.empty())
    throw ParseError(name, FileLocation::at_line(header_line.number + 1),
                     "expected at least one row of values after the header");
  return series;
}

}  // namespace duet::cli
