#include "common.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/text_table.hpp"
#include "duet/render/body_renderer.hpp"

namespace duet::cli {

ReadOptions MotionReadFlags::to_options() const {
  ReadOptions options;
  if (!unit.empty()) options.mm_per_unit = parse_length_unit(unit);
  options.lenient = lenient;
  if (!skeleton.empty()) options.skeleton = skeleton;
  if (!columns.empty()) options.column_spec = columns;
  return options;
}

void add_motion_read_flags(CLI::App* command, MotionReadFlags& flags) {
  command->add_option("--unit", flags.unit,
                      "source length unit where the file does not say: mm, cm, m, inch, cmu "
                      "(56.444 mm)");
  command->add_flag("--lenient", flags.lenient,
                    "read a slightly wrong file where reading it needs a guess, with a warning "
                    "(what reads unambiguously is read without it)");
  command->add_option("--skeleton", flags.skeleton,
                      "ASF skeleton for AMC input (default: <subject>.asf beside the file)");
  command->add_option("--columns", flags.columns,
                      "column spec for point-text input (default: 'dt n xyz*', the hhi layout)");
}

LoadedMotion read_motion_reporting(const std::filesystem::path& path,
                                   const MotionReadFlags& flags) {
  auto loaded = read_motion(path, flags.to_options());
  for (const auto& warning : loaded.warnings) warn(warning);
  return loaded;
}

std::string with_flag_names(
    std::string message,
    std::initializer_list<std::pair<std::string_view, std::string_view>> names) {
  std::string out;
  std::size_t start = 0;
  while (start <= message.size()) {
    std::size_t end = message.find("; ", start);
    if (end == std::string::npos) end = message.size();
    std::string problem = message.substr(start, end - start);
    // The options' prefix: "response choice: ", "invalid HMM training options: ".
    if (const std::size_t colon = problem.find(": "); colon != std::string::npos) {
      for (const auto& [field, flag] : names) {
        if (problem.compare(colon + 2, field.size(), field) == 0 &&
            problem.compare(colon + 2 + field.size(), 6, " must ") == 0) {
          problem = problem.substr(colon + 2);
          break;
        }
      }
    }
    for (const auto& [field, flag] : names) {
      if (problem.compare(0, field.size(), field) == 0 &&
          problem.compare(field.size(), 6, " must ") == 0) {
        problem = std::string(flag) + problem.substr(field.size());
        break;
      }
    }
    out += (out.empty() ? "" : "; ") + problem;
    start = end + 2;
  }
  return out;
}

void print_json(const nlohmann::json& value) { std::cout << value.dump(2) << std::endl; }

ClipPreparationOptions FirstFrameFlags::to_options(std::optional<double> fps,
                                                   std::vector<std::string>& problems) const {
  ClipPreparationOptions options;
  if (drop_first) options.drop_first = *drop_first;
  options.keep_rest_pose = keep_rest_pose;
  options.fps = fps;
  for (const std::string& problem : options.problems())
    problems.push_back(
        with_flag_names(problem, {{"drop_first", "--drop-first"}, {"fps", "--fps"}}));
  if (drop_first && keep_rest_pose) {
    problems.push_back("give --drop-first N or --keep-rest-pose, not both");
  }
  return options;
}

void add_first_frame_flags(CLI::App* command, FirstFrameFlags& flags, const std::string& inputs) {
  command->add_option_function<long>(
      "--drop-first", [&flags](const long& count) { flags.drop_first = count; },
      fmt::format("drop exactly this many frames from the start of {} (default: frame 0 only "
                  "when it is an added rest pose, as in CMU BVH files)",
                  inputs));
  command->add_flag("--keep-rest-pose", flags.keep_rest_pose,
                    "keep frame 0 even when it looks like an added rest pose (arms out, far "
                    "from frame 1)");
}

void warn_preparation(const PreparedClip& prepared) {
  for (std::size_t i = 0; i < prepared.warnings.size(); ++i) {
    if (i == 0 && prepared.rest_pose_dropped) {
      warn(prepared.warnings[i] + " (--keep-rest-pose or --drop-first 0 keeps it)");
    } else {
      warn(prepared.warnings[i]);
    }
  }
}

bool is_video_path(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".mp4" || ext == ".avi" || ext == ".mkv" || ext == ".mov";
}

void warn(const std::string& message) { fmt::print(stderr, "duet: warning: {}\n", message); }

std::unique_ptr<VideoFileWriter> open_video(const std::filesystem::path& path, double fps,
                                            cv::Size size, bool colour) {
  auto video = std::make_unique<VideoFileWriter>(path, fps, size, colour);
  if (video->fell_back())
    warn(fmt::format("no MP4 codec opened; writing Motion-JPEG to {} instead of {}",
                     video->path().string(), path.string()));
  return video;
}

ProgressBar::ProgressBar(std::string label, long total)
    : label_(std::move(label)), total_(total > 0 ? total : 1), tty_(::isatty(2) != 0) {}

void ProgressBar::update(long done) {
  const long percent = std::min<long>(100, done * 100 / total_);
  if (tty_) {
    if (percent == last_printed_) return;
    const int width = 30;
    const int filled = static_cast<int>(percent * width / 100);
    fmt::print(stderr, "\r{:<12} [{}{}] {:3d}% ({}/{})", label_, std::string(filled, '#'),
               std::string(width - filled, '.'), percent, done, total_);
  } else {
    if (percent / 10 == last_printed_ / 10 && last_printed_ >= 0) return;
    fmt::print(stderr, "{}: {}% ({}/{})\n", label_, percent, done, total_);
  }
  last_printed_ = percent;
}

void ProgressBar::finish() {
  if (finished_) return;
  finished_ = true;
  update(total_);
  if (tty_) fmt::print(stderr, "\n");
}

ProgressBar::~ProgressBar() {
  if (tty_ && last_printed_ >= 0 && !finished_) fmt::print(stderr, "\n");
}

std::vector<std::string> split_fields(const std::string& text) {
  // A manual scan rather than getline: getline drops a trailing empty field ("3,4,").
  std::vector<std::string> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    fields.push_back(
        text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
    if (comma == std::string::npos) return fields;
    begin = comma + 1;
  }
}

bool parse_number_list(const std::string& text, std::size_t count, std::vector<double>& values) {
  const std::vector<std::string> fields = split_fields(text);
  if (fields.size() != count) return false;
  values.assign(count, 0.0);
  for (std::size_t i = 0; i < count; ++i) {
    if (!text_table::parse_double(fields[i], values[i]) || !std::isfinite(values[i])) return false;
  }
  return true;
}

std::string default_light_text() {
  const Eigen::Vector3d& l = ShadingOptions{}.light_direction;
  return fmt::format("{},{},{}", l.x(), l.y(), l.z());
}

bool parse_triple(const std::string& text, std::array<double, 3>& values) {
  std::vector<double> v;
  if (!parse_number_list(text, 3, v)) return false;
  std::copy(v.begin(), v.end(), values.begin());
  return true;
}

std::vector<long> parse_integer_list(const std::string& text, const std::string& option,
                                     long min_value) {
  if (text.empty()) {
    throw InvalidArgument(fmt::format("{}: empty list (expected integers n1,n2,…)", option));
  }
  std::vector<long> out;
  for (const std::string& field : split_fields(text)) {
    long value = 0;
    std::size_t used = 0;
    try {
      value = std::stol(field, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    // stol skips leading blanks and stops at trailing junk: only an exact integer counts.
    const bool blank_first = !field.empty() && std::isspace(static_cast<unsigned char>(field[0]));
    if (field.empty() || used != field.size() || blank_first) {
      throw InvalidArgument(
          fmt::format("{}: '{}' (field {} of '{}') is not an integer (expected n1,n2,…)", option,
                      field, out.size() + 1, text));
    }
    if (value < min_value) {
      throw InvalidArgument(fmt::format("{}: {} (field {} of '{}') is less than {}", option, value,
                                        out.size() + 1, text, min_value));
    }
    out.push_back(value);
  }
  return out;
}

std::vector<long> parse_integer_list(const std::string& text, const std::string& option,
                                     long min_value, std::vector<std::string>& problems) {
  try {
    return parse_integer_list(text, option, min_value);
  } catch (const InvalidArgument& e) {
    problems.emplace_back(e.what());
    return {};
  }
}

FolderGuard::~FolderGuard() {
  std::error_code ignored;
  if (!keep && !path.empty()) std::filesystem::remove_all(path, ignored);
}

void add_body_size_flags(CLI::App* command, BodySizeFlags& flags) {
  command->add_option("--body-size", flags.file, "body-size file (JSON) for the cone radii");
  command->add_option("--height", flags.height_mm,
                      "body height in mm that scales the default cone radii (default 1750)");
}

void check_body_size_flags(const BodySizeFlags& flags, std::string& problems) {
  if (!(flags.height_mm >= 0.0 && flags.height_mm <= 3000.0))
    problems += fmt::format("; --height must be in (0, 3000] mm, got {}", flags.height_mm);
  if (flags.height_mm > 0.0 && !flags.file.empty())
    problems += "; give --body-size or --height, not both";
}

BodySize body_size_from(const BodySizeFlags& flags) {
  return !flags.file.empty() ? read_body_size(flags.file)
                             : default_body_size(flags.height_mm > 0.0 ? flags.height_mm : 1750.0);
}

}  // namespace duet::cli
