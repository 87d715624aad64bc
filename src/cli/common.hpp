// Pieces every subcommand shares: the motion-reading options (--unit, --lenient, --skeleton),
// JSON output, warnings on standard error, and a progress bar.
#pragma once

#include <CLI/CLI.hpp>
#include <array>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "duet/body/body_model.hpp"
#include "duet/io/clip_preparation.hpp"
#include "duet/io/motion_file.hpp"
#include "duet/vision/video_io.hpp"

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

/// `--drop-first N | --keep-rest-pose`: what is dropped from the start of every motion file
/// before it is modelled (duet/io/clip_preparation.hpp). Neither given: frame 0 is dropped when
/// it is an added rest pose (the CMU BVH files' T-pose), with a warning.
struct FirstFrameFlags {
  std::optional<long> drop_first;
  bool keep_rest_pose = false;
  /// The library's options (gap filling on; resampling to `fps` when given). Appends what is
  /// wrong, named by flag, to `problems`.
  ClipPreparationOptions to_options(std::optional<double> fps,
                                    std::vector<std::string>& problems) const;
};
/// Adds --drop-first and --keep-rest-pose; `inputs` names what they apply to ("every input").
void add_first_frame_flags(CLI::App* command, FirstFrameFlags& flags,
                           const std::string& inputs = "every input");
/// Prints a prepared clip's warnings on standard error (a dropped rest pose's with the flags
/// that keep it).
void warn_preparation(const PreparedClip& prepared);

/// Whether `path` names a video file by its extension (.mp4, .avi, .mkv, .mov; any case).
bool is_video_path(const std::filesystem::path& path);

/// A library option's problem told with the flag's name: every `field` of `names` that starts a
/// problem ("states must be ≥ 1, got 0" → "--states must be ≥ 1, got 0") is replaced by its
/// flag, and the options' own prefix ("response choice: ") dropped. The library owns the
/// checks; the command line adds only the names users typed.
std::string with_flag_names(
    std::string message,
    std::initializer_list<std::pair<std::string_view, std::string_view>> names);
void print_json(const nlohmann::json& value);
void warn(const std::string& message);  ///< "duet: warning: …" on standard error
/// A VideoFileWriter for `path`, with a warning when no MP4 codec opened and the video went to
/// `<stem>.avi` instead.
std::unique_ptr<VideoFileWriter> open_video(const std::filesystem::path& path, double fps,
                                            cv::Size size, bool colour = true);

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

/// `--body-size FILE | --height MM`: the cone radii of the body model (docs/body.md), shared by the
/// commands that render bodies.
struct BodySizeFlags {
  std::string file;
  double height_mm = 0.0;  // 0: not given
};
void add_body_size_flags(CLI::App* command, BodySizeFlags& flags);
/// Appends "; …" for a height outside (0, 3000] mm or both flags given.
void check_body_size_flags(const BodySizeFlags& flags, std::string& problems);
/// The file's sizes, else default_body_size(height, 1750 mm when not given).
BodySize body_size_from(const BodySizeFlags& flags);

/// A folder an output is assembled in before it is renamed into place: removed on
/// destruction (a failed command leaves nothing) unless `keep` was set after the rename.
struct FolderGuard {
  std::filesystem::path path;
  bool keep = false;
  FolderGuard() = default;
  FolderGuard(const FolderGuard&) = delete;
  FolderGuard& operator=(const FolderGuard&) = delete;
  ~FolderGuard();
};

/// The fields of a comma-separated text, empty ones kept ("3,4," → "3", "4", "").
std::vector<std::string> split_fields(const std::string& text);
/// Parses exactly `count` comma-separated finite numbers ("x,y,z", "x,y,w,h") into `values`;
/// false (values unspecified) otherwise.
bool parse_number_list(const std::string& text, std::size_t count, std::vector<double>& values);
/// The library's default light direction (ShadingOptions) as the flags spell it, "x,y,z".
std::string default_light_text();
/// "x,y,z" (a place, a light direction, a colour) as three finite numbers; false otherwise.
bool parse_triple(const std::string& text, std::array<double, 3>& values);

/// Parses a comma-separated list of integers such as `--split 46,97,133` or
/// `--states-per-part 15,11,19` (thesis §7.5). Every field must be a whole integer ≥ `min_value`.
/// Throws InvalidArgument naming `option`, the bad field and what was expected; an empty text
/// or an empty field is an error too.
std::vector<long> parse_integer_list(const std::string& text, const std::string& option,
                                     long min_value);
/// The same, for validation that lists every problem at once: on an error the message is
/// appended to `problems` and the result is empty.
std::vector<long> parse_integer_list(const std::string& text, const std::string& option,
                                     long min_value, std::vector<std::string>& problems);

}  // namespace duet::cli
