#include "common.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>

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
                    "read what can be read unambiguously from a slightly wrong file, with a "
                    "warning");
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

void print_json(const nlohmann::json& value) { std::cout << value.dump(2) << std::endl; }

void warn(const std::string& message) { fmt::print(stderr, "duet: warning: {}\n", message); }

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

}  // namespace duet::cli
