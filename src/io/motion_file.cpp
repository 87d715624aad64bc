// One entry point for every motion format: choose the reader by option, extension or content.
#include "duet/io/motion_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <regex>

#include "duet/io/asf_amc.hpp"
#include "duet/io/bvh.hpp"
#include "duet/io/c3d.hpp"
#include "duet/io/error.hpp"
#include "duet/io/hhi.hpp"
#include "duet/io/point_text.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/trc.hpp"

namespace duet {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// The first bytes of a file, enough to recognise a header.
std::string file_start(const std::filesystem::path& path, std::size_t bytes) {
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw IoError(fmt::format("{}: cannot open for reading", path.string()));
  std::string start(bytes, '\0');
  stream.read(start.data(), static_cast<std::streamsize>(bytes));
  start.resize(static_cast<std::size_t>(stream.gcount()));
  return start;
}

// Content sniffing for a file whose extension does not say (or says .csv / .txt, which both
// pose CSV and point text use).
std::string sniff_format(const std::filesystem::path& path) {
  const std::string start = file_start(path, 512);
  std::string_view text = start;
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front())))
    text.remove_prefix(1);
  if (text.rfind("frame,time_s", 0) == 0) return "csv";
  if (text.rfind("HIERARCHY", 0) == 0) return "bvh";
  if (text.rfind("PathFileType", 0) == 0) return "trc";
  // C3D: byte 1 of the first block is 0x50, the header's key.
  if (start.size() >= 2 && static_cast<unsigned char>(start[1]) == 0x50) return "c3d";
  return "";
}

}  // namespace

double parse_length_unit(const std::string& name) {
  const std::string unit = lower(name);
  if (unit == "mm") return 1.0;
  if (unit == "cm") return 10.0;
  if (unit == "m") return 1000.0;
  if (unit == "inch" || unit == "in") return 25.4;
  if (unit == "cmu") return kCmuUnitMm;
  throw InvalidArgument(fmt::format(
      "unknown length unit '{}' (expected mm, cm, m, inch or cmu = {} mm)", name, kCmuUnitMm));
}

std::string format_from_extension(const std::filesystem::path& path) {
  const std::string ext = lower(path.extension().string());
  if (ext == ".bvh") return "bvh";
  if (ext == ".amc") return "amc";
  if (ext == ".c3d") return "c3d";
  if (ext == ".trc") return "trc";
  if (ext == ".csv") return "csv";
  if (ext == ".txt") return "text";
  return "";
}

std::vector<std::string> ReadOptions::problems() const {
  std::vector<std::string> p;
  if (mm_per_unit && !(*mm_per_unit > 0.0 && std::isfinite(*mm_per_unit)))
    p.push_back(fmt::format("mm_per_unit must be finite and > 0, got {}", *mm_per_unit));
  const std::string name = lower(format);
  if (!(name.empty() || name == "bvh" || name == "amc" || name == "c3d" || name == "trc" ||
        name == "csv" || name == "text"))
    p.push_back(fmt::format("format must be bvh, amc, c3d, trc, csv or text, got '{}'", format));
  return p;
}

void ReadOptions::validate() const { throw_problems("read options", problems()); }

LoadedMotion read_motion(const std::filesystem::path& path, const ReadOptions& options) {
  options.validate();
  if (!std::filesystem::exists(path)) throw IoError(fmt::format("{}: no such file", path.string()));
  if (std::filesystem::is_directory(path)) {
    throw IoError(fmt::format("{}: is a folder, not a motion file", path.string()));
  }
  LoadedMotion loaded;
  std::string format = lower(options.format);
  if (format.empty()) {
    format = format_from_extension(path);
    // A .csv or .txt may hold either text layout; the pose CSV header decides.
    if (format == "text" || format == "csv") {
      format = sniff_format(path) == "csv" ? "csv" : "text";
    } else if (format.empty()) {
      format = sniff_format(path);
    }
  }
  if (format.empty()) {
    throw ParseError(path.string(), {},
                     "expected a motion file (.bvh, .amc, .c3d, .trc, .csv, .txt) or --format");
  }
  loaded.format = format;
  auto& warnings = loaded.warnings;
  if (format == "bvh" || format == "amc") {
    SkeletalMotion motion =
        format == "bvh" ? read_bvh(path, options, warnings) : read_amc(path, options, warnings);
    loaded.clip = forward_kinematics(motion);
    loaded.skeletal = std::move(motion);
  } else if (format == "c3d") {
    loaded.clip = read_c3d(path, options, warnings);
  } else if (format == "trc") {
    loaded.clip = read_trc(path, options, warnings);
  } else if (format == "csv") {
    loaded.clip = read_pose_csv(path, options, warnings);
  } else if (format == "text") {
    // A file named like the hhi recordings (pair_P_rec_R_user_U.txt) in the default layout gets
    // hhi's joint names, so models trained through read_motion match hhi::read_user's clips.
    static const std::regex hhi_name(R"(pair_\d+_rec_\d+_user_\d+\.txt)");
    const bool hhi_layout =
        !options.column_spec && std::regex_match(path.filename().string(), hhi_name);
    loaded.clip = hhi_layout ? hhi::read_user(path, options, warnings)
                             : read_point_text(path, {}, options, warnings);
  } else {
    throw InvalidArgument(fmt::format(
        "unknown motion format '{}' (expected bvh, amc, c3d, trc, csv or text)", options.format));
  }
  return loaded;
}

void write_motion(const std::filesystem::path& path, const MotionClip& clip) {
  const std::string format = format_from_extension(path);
  if (format == "csv") {
    write_pose_csv(path, clip);
  } else if (format == "trc") {
    write_trc(path, clip);
  } else if (format == "bvh") {
    throw InvalidArgument(fmt::format(
        "{}: BVH holds a skeleton with joint rotations, and a clip of points has none; write "
        "a .csv or .trc, or write the skeletal motion with write_bvh",
        path.string()));
  } else {
    throw InvalidArgument(
        fmt::format("{}: cannot write motion with extension '{}' (expected .csv or .trc)",
                    path.string(), path.extension().string()));
  }
}

}  // namespace duet
