// Reader for C3D marker files (the biomechanics binary format): header, parameter section,
// 3D point data; Intel, DEC (VAX) and MIPS processor types; integer and float storage (issue #2).
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "duet/io/motion_clip.hpp"
#include "duet/io/motion_file.hpp"

namespace duet {

/// Parses a whole C3D file held in memory into a clip of its 3D points (analog data is skipped).
///
/// * Layout: 512-byte blocks; the header (block 1) gives the parameter block, the point count,
///   analog values per frame, first/last frame, scale, data start block and rate; the parameter
///   section (key 0x50, processor type 84 Intel / 85 DEC / 86 MIPS) gives POINT:USED, SCALE, RATE,
///   LABELS (LABELS2…), UNITS, DATA_START, FRAMES, which take precedence over the header.
/// * Storage: POINT:SCALE < 0 means IEEE/VAX floats (coordinates as stored), > 0 means int16 ×
///   scale. The 4th word of a point is its residual; residual < 0 marks a gap → NaN.
/// * Units: POINT:UNITS mm, cm, m, in → mm. Without the parameter options.mm_per_unit is used, else
///   mm (the C3D convention).
/// * Points with empty labels are named P<n> (1-based); so are all points of a header-only read.
/// Lenient cases (strict throws ParseError with lenient_could_read = true; lenient reads and
/// warns): a missing or corrupt parameter section with an intact header (points read from the
/// header); fewer frames in the file than the count says (whole frames present are read);
/// repeated labels (made unique with a "#k" suffix). Every read is bounds-checked; counts that
/// the file cannot hold are rejected before allocating. Errors carry the byte offset.
MotionClip parse_c3d(std::span<const std::uint8_t> bytes, const std::string& source_name,
                     const ReadOptions& options, std::vector<std::string>& warnings);

/// Reads a C3D file (see parse_c3d). Throws IoError if it cannot be opened.
MotionClip read_c3d(const std::filesystem::path& path, const ReadOptions& options,
                    std::vector<std::string>& warnings);

}  // namespace duet
