// BVH (Biovision Hierarchy) reading and writing: a skeleton of joints with per-frame channel
// values, the format of the CMU two-person trials (docs/io.md).
// Forward kinematics to joint positions is in skeleton.hpp.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "duet/io/motion_file.hpp"
#include "duet/io/skeleton.hpp"

namespace duet {

/// Parses BVH text. Accepts any channel order, joints with 3 or 6 channels, End Sites (which
/// become channel-less joints named "<parent>_End" with end_site = true), LF, CRLF or CR line
/// ends, tabs or spaces, numbers with exponents. fps is 1 / Frame Time, snapped to the integer
/// rate when the written frame time is that rate's reciprocal rounded to its printed digits
/// (".0083333" gives exactly 120).
///
/// Position channels: added to the joint's OFFSET (skeleton.hpp), except in a file where they
/// are each joint's whole translation — most non-root joints with position channels and a
/// nonzero OFFSET hold that OFFSET in every frame (within 1 %), as MotionBuilder-style exports
/// with 6 channels on every joint do (the Bandai Namco set). There each such joint's OFFSET
/// becomes its frame-0 translation and its channels the change from it, with a warning, so the
/// positions are the file's and the bones are not counted twice.
///
/// Units: BVH does not state its unit, so mm_per_unit is options.mm_per_unit when given, else
/// the unit (mm, cm, m, inch, cmu) that makes the rest skeleton's extent closest to 1700 mm,
/// with a warning in `warnings` (for a file of whole translations, the rest skeleton of its
/// bones only: the joints whose translation moves, e.g. the hips, are left at their parent).
///
/// Throws ParseError (source_name, 1-based line, what was expected) for malformed input. With
/// options.lenient, a header frame count larger or smaller than the data and a cut-off last
/// frame line are read as far as unambiguous and reported in `warnings`; without it those
/// files throw with lenient_could_read() = true. Non-finite numbers and malformed hierarchies
/// are never accepted.
SkeletalMotion parse_bvh(std::string_view text, const std::string& source_name,
                         const ReadOptions& options, std::vector<std::string>& warnings);

/// Reads a BVH file (see parse_bvh). Throws IoError when it cannot be read.
SkeletalMotion read_bvh(const std::filesystem::path& path, const ReadOptions& options,
                        std::vector<std::string>& warnings);

/// The text of a BVH file holding `motion` (offsets and translations in its source units,
/// values with 6 decimals). Joints are written depth-first, children in index order, and the
/// channel columns follow that order. Throws InvalidArgument for what BVH cannot hold: a
/// non-identity bone axis (ASF), a joint whose channel count is not 3 or 6, an End Site with
/// channels or children, more than one root, a name with white space, non-finite values.
std::string format_bvh(const SkeletalMotion& motion);

/// Writes format_bvh(motion) to `path` atomically.
void write_bvh(const std::filesystem::path& path, const SkeletalMotion& motion);

/// The guess parse_bvh makes for a file that does not state its unit.
struct LengthUnitGuess {
  std::string unit;           ///< "mm", "cm", "m", "inch" or "cmu"
  double mm_per_unit = 1.0;   ///< parse_length_unit(unit)
  double extent_units = 0.0;  ///< largest extent of the rest pose along x, y or z, source units
};
/// Chooses the unit whose extent in mm is closest to 1700 mm in log ratio, from the rest pose
/// (every joint's offset chain, End Sites included). A skeleton of zero extent gives "mm".
LengthUnitGuess guess_length_unit(const Skeleton& skeleton);

}  // namespace duet
