// Reader for CMU's Acclaim skeleton (ASF) and motion (AMC) files, mapped onto the shared
// Skeleton / SkeletalMotion so forward_kinematics gives CMU's joint positions (docs/io.md).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "duet/io/motion_file.hpp"
#include "duet/io/skeleton.hpp"

namespace duet {

/// Parses ASF text into a Skeleton.
///
/// Mapping (chosen so that the shared FK reproduces CMU's: bone end = parent end +
/// R_global · direction · length, R_global = R_global(parent) · C · M · C⁻¹):
/// * Joint "root" is the ASF root: offset = `position`, axis = `orientation` (in `axis` order),
///   channels from `order`.
/// * Every bone b becomes Joint b sitting at the *start* of the bone (its parent bone's end, or
///   the root) and carrying b's rotation: Joint::axis = C (the bone's `axis` angles), channels from
///   `dof`. Its offset is the parent bone's direction × length, in the ASF global frame: the shared
///   local transform axis · R · axisᵀ is the identity at rest, so no change of frame is needed.
/// * A bone with no children gets an End Site "<bone>_End" at its end. So every bone end is a
///   point (inner ends as the child joints); this is the structure of CMU's BVH conversion
///   (root + 30 bones = 31 joints for a CMU skeleton).
/// * Rotation order: ASF lists rotations in the order they apply (`dof rx ry rz` is
///   M = Rz·Ry·Rx), the shared Joint multiplies left to right, so the rotation channels are
///   listed in reverse, in place: `dof rx ry rz` → Zrotation Yrotation Xrotation,
///   `order TX TY TZ RX RY RZ` → Xposition Yposition Zposition Zrotation Yrotation Xrotation.
///   `axis` angles follow the same rule (`XYZ`: C = Rz·Ry·Rx). The length dof `l` is rejected.
/// * Units: `:units length L` means 1 unit = 1/L inch (CMU: 0.45 → 56.444 mm); only if the
///   file has no length unit is options.mm_per_unit used, else inches (the Acclaim default, 1.0)
///   with a warning. `angle deg|rad` sets how axis, orientation and limits are read. The unit (mm
///   per source unit) goes to *mm_per_unit_out.
/// Offsets are in source units. Throws ParseError naming `source_name` and the line.
Skeleton parse_asf(std::string_view text, const std::string& source_name,
                   const ReadOptions& options, std::vector<std::string>& warnings,
                   double* mm_per_unit_out);

/// Reads an ASF file (see parse_asf). Throws IoError if it cannot be opened.
Skeleton read_asf(const std::filesystem::path& asf, const ReadOptions& options,
                  std::vector<std::string>& warnings, double* mm_per_unit_out);

/// Parses AMC text against `skeleton` (from parse_asf).
///
/// Layout: optional `#` comments, `:FULLY-SPECIFIED`, `:DEGREES` or `:RADIANS` (neither: degrees,
/// as CMU writes), then frames: a frame number line, then one `bone v1 v2 …` line per bone with
/// dofs, values in `dof` (root: `order`) order.
/// * Frame numbers must increase by one (the first may be any number).
/// * A bone absent from a frame is set to its rest pose (0): a file that promises
///   :FULLY-SPECIFIED and omits a bone is an error in strict mode (lenient_could_read = true), in
///   lenient mode a warning; without the keyword it is allowed, with a warning counting them.
/// * AMC holds no frame rate: fps = 120 (CMU's capture rate) and a note in `warnings`.
/// Rotations are stored in degrees, translations in source units; mm_per_unit is stored.
SkeletalMotion parse_amc(std::string_view text, const std::string& source_name,
                         const Skeleton& skeleton, double mm_per_unit, const ReadOptions& options,
                         std::vector<std::string>& warnings);

/// Reads an AMC file with its skeleton: options.skeleton, else default_asf_for(amc). A missing
/// skeleton is a ParseError naming both the AMC and the ASF path looked for.
SkeletalMotion read_amc(const std::filesystem::path& amc, const ReadOptions& options,
                        std::vector<std::string>& warnings);

/// The subject's skeleton beside an AMC: "dir/01_01.amc" → "dir/01.asf" (the stem up to its first
/// '_'; a stem without '_' is used whole).
std::filesystem::path default_asf_for(const std::filesystem::path& amc);

/// AMC files carry no rate; CMU captured at 120 fps.
inline constexpr double kAmcDefaultFps = 120.0;

}  // namespace duet
