// Pieces every subcommand shares: the motion-reading options (--unit, --lenient, --skeleton),
// JSON output, warnings on standard error, and a progress bar.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "duet/io/motion_file.hpp"

namespace duet::cli {

/// The options of every command that reads motion. `unit` is empty when not given.
struct MotionReadFlags {
  std::string unit;
  bool lenient = false;
  std::string skeleton;
  std::string columns;
  ReadOptions to_options() const;
};
void add_motion_read_flags(CLI::App* command, MotionReadFlags& flags);

/// Reads a motion file with the flags, printing the reader's warnings on standard error.
LoadedMotion read_motion_reporting(const std::filesystem::path& path, const MotionReadFlags& flags);

void print_json(const nlohmann::json& value);
void warn(const std::string& message);  ///< "duet: warning: …" on standard error

/// A one-line progress bar on standard error, redrawn in place when it is a terminal and
/// printed at most every 10 % otherwise. Cheap enough to call every frame.
class ProgressBar {
 public:
  ProgressBar(std::string label, long total);
  void update(long done);
  void finish();
  ~ProgressBar();

 private:
  std::string label_;
  long total_;
  long last_printed_ = -1;
  bool tty_;
  bool finished_ = false;
};

}  // namespace duet::cli
