#include "duet/io/hhi.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <regex>
#include <tuple>

#include "duet/io/error.hpp"
#include "duet/io/point_text.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/text_table.hpp"

namespace duet::hhi {

const std::vector<std::string>& joint_names() {
  static const std::vector<std::string> names = {"torso",   "head",    "shoulder_3", "shoulder_4",
                                                 "elbow_5", "elbow_6", "hand_7",     "hand_8"};
  return names;
}

const std::array<Action, 4>& actions() {
  static const std::array<Action, 4> list = {
      {{"shaking", 's'}, {"waving", 'w'}, {"rocket", 'r'}, {"parachute", 'p'}}};
  return list;
}

std::vector<Annotation> parse_annotations(std::string_view text, const std::string& source_name) {
  std::vector<Annotation> annotations;
  for (const auto& line : text_table::split_lines(text)) {
    auto fields = text_table::split_fields(line.text, ' ');
    if (fields.empty()) continue;
    auto fail = [&](const std::string& expected) {
      throw ParseError(source_name, {line.number, {}}, expected);
    };
    if (fields.size() != 6) {
      fail(fmt::format("expected 6 fields 'action pair rec start stop leader', got {}",
                       fields.size()));
    }
    Annotation a;
    auto action = std::find_if(actions().begin(), actions().end(), [&](const Action& x) {
      return fields[0].size() == 1 && fields[0][0] == x.letter;
    });
    if (action == actions().end()) {
      fail(fmt::format("expected an action letter s, w, r or p, got '{}'", fields[0]));
    }
    a.action = std::string(action->folder);
    std::array<double, 5> numbers{};
    for (std::size_t i = 0; i < 5; ++i) {
      if (!text_table::parse_double(fields[i + 1], numbers[i]) || numbers[i] < 0 ||
          numbers[i] != std::floor(numbers[i]) || numbers[i] > 1e9) {
        fail(fmt::format("expected a non-negative integer in field {}, got '{}'", i + 2,
                         fields[i + 1]));
      }
    }
    a.pair = static_cast<int>(numbers[0]);
    a.recording = static_cast<int>(numbers[1]);
    a.start_frame = static_cast<Eigen::Index>(numbers[2]);
    a.stop_frame = static_cast<Eigen::Index>(numbers[3]);
    if (a.start_frame > a.stop_frame) {
      fail(fmt::format("expected start <= stop, got {} > {}", a.start_frame, a.stop_frame));
    }
    if (numbers[4] > 1) fail(fmt::format("expected leader 0 or 1, got '{}'", fields[5]));
    a.leader_user = static_cast<int>(numbers[4]) + 1;
    annotations.push_back(a);
  }
  return annotations;
}

std::vector<Annotation> read_annotations(const std::filesystem::path& path) {
  return parse_annotations(text_table::read_file(path), path.string());
}

std::vector<Recording> list_recordings(const std::filesystem::path& root) {
  if (!std::filesystem::is_directory(root)) {
    throw IoError(fmt::format("{}: not a folder of hhi recordings", root.string()));
  }
  std::vector<Annotation> annotations;
  if (std::filesystem::exists(root / "annotation.txt")) {
    annotations = read_annotations(root / "annotation.txt");
  }
  static const std::regex kUserFile(R"(pair_(\d+)_rec_(\d+)_user_1\.txt)");
  std::vector<Recording> recordings;
  for (std::size_t ai = 0; ai < actions().size(); ++ai) {
    const auto folder = root / std::string(actions()[ai].folder);
    if (!std::filesystem::is_directory(folder)) continue;
    std::vector<Recording> found;
    for (const auto& entry : std::filesystem::directory_iterator(folder)) {
      std::smatch match;
      const std::string name = entry.path().filename().string();
      if (!std::regex_match(name, match, kUserFile)) continue;
      Recording r;
      r.action = std::string(actions()[ai].folder);
      r.pair = std::stoi(match[1].str());
      r.recording = std::stoi(match[2].str());
      r.user_files = {entry.path(),
                      folder / fmt::format("pair_{}_rec_{}_user_2.txt", r.pair, r.recording)};
      if (!std::filesystem::exists(r.user_files[1])) {
        throw ParseError(r.user_files[1].string(), {},
                         fmt::format("expected the user-2 file of {}", name));
      }
      for (const auto& a : annotations) {
        if (a.action == r.action && a.pair == r.pair && a.recording == r.recording) {
          r.annotation = a;
        }
      }
      found.push_back(std::move(r));
    }
    std::sort(found.begin(), found.end(), [](const Recording& x, const Recording& y) {
      return std::tie(x.pair, x.recording) < std::tie(y.pair, y.recording);
    });
    recordings.insert(recordings.end(), found.begin(), found.end());
  }
  return recordings;
}

MotionClip read_user(const std::filesystem::path& path, const ReadOptions& options,
                     std::vector<std::string>& warnings) {
  ReadOptions text_options = options;
  text_options.column_spec = std::string(kDefaultPointTextSpec);
  return read_point_text(path, joint_names(), text_options, warnings);
}

Pair read_pair(const Recording& recording, const ReadOptions& options,
               std::vector<std::string>& warnings) {
  Pair pair;
  pair.leader_user = recording.leader_user();
  if (!recording.annotation) {
    warnings.push_back(
        fmt::format("{} pair {} recording {}: no annotation; user 1 taken as leader A",
                    recording.action, recording.pair, recording.recording));
  }
  const int a_index = pair.leader_user - 1;
  pair.a = read_user(recording.user_files[a_index], options, warnings);
  pair.b = read_user(recording.user_files[1 - a_index], options, warnings);
  if (pair.a.frames() != pair.b.frames()) {
    const Eigen::Index frames = std::min(pair.a.frames(), pair.b.frames());
    if (!options.lenient) {
      throw DimensionError(
          fmt::format("{} and {}: frame counts of the two users", recording.user_files[0].string(),
                      recording.user_files[1].string()),
          pair.a.frames(), pair.b.frames());
    }
    warnings.push_back(fmt::format(
        "{} pair {} recording {}: users have {} and {} frames; both cut to {}", recording.action,
        recording.pair, recording.recording, pair.a.frames(), pair.b.frames(), frames));
    pair.a.positions_mm.conservativeResize(frames, Eigen::NoChange);
    pair.b.positions_mm.conservativeResize(frames, Eigen::NoChange);
  }
  return pair;
}

}  // namespace duet::hhi
