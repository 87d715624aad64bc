// Reading and writing motion files of every supported format through one entry point, with
// the unit, lenient-mode and skeleton options every command shares (docs/io.md).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "duet/io/motion_clip.hpp"
#include "duet/io/skeleton.hpp"

namespace duet {

/// Millimetres per unit for a unit name: mm, cm, m, inch, cmu (56.444 mm). Throws
/// InvalidArgument for anything else.
double parse_length_unit(const std::string& name);
inline constexpr double kCmuUnitMm = 56.444;

struct ReadOptions {
  /// Source length unit in mm, used where the file does not say its own unit.
  std::optional<double> mm_per_unit;
  /// Read a slightly wrong file where reading it needs a guess, with a warning. What a vendor's
  /// software writes and can be read unambiguously (repeated marker names, a file cut inside a
  /// frame, parameters that disagree with the header) reads without it, with a warning too.
  bool lenient = false;
  /// ASF skeleton for an AMC file; default: the .asf beside it named by the subject.
  std::optional<std::filesystem::path> skeleton;
  /// Column spec for point text files (see point_text.hpp); default: hhi's layout.
  std::optional<std::string> column_spec;
  /// Force a format ("bvh", "amc", "c3d", "trc", "csv", "text"; any case); default: by
  /// extension/content.
  std::string format;

  /// Every problem ("mm_per_unit must be finite and > 0, got 0"): mm_per_unit finite and > 0
  /// when set, format empty or one of the names above. read_motion checks them first.
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "read options: …" listing every problem.
  void validate() const;
};

/// What a reader produced. `clip` is always set (positions in mm); `skeletal` only for BVH and
/// AMC. `warnings` holds what the reader worked around (file, place and what was wrong: a
/// standard broken in a way that reads unambiguously, or what lenient mode guessed), and notes
/// such as an assumed unit; the library never prints them.
struct LoadedMotion {
  std::string format;
  MotionClip clip;
  std::optional<SkeletalMotion> skeletal;
  std::vector<std::string> warnings;
};

/// Reads any supported motion file. Throws ParseError (file, place, what was expected),
/// InvalidArgument for bad options (ReadOptions::validate).
LoadedMotion read_motion(const std::filesystem::path& path, const ReadOptions& options = {});

/// Format name for a path from its extension: bvh, amc, c3d, trc, csv, text; "" if unknown.
std::string format_from_extension(const std::filesystem::path& path);

/// Writes a clip by extension: .csv (pose CSV), .trc; .bvh needs a skeleton (write_bvh).
/// Written atomically.
void write_motion(const std::filesystem::path& path, const MotionClip& clip);

}  // namespace duet
