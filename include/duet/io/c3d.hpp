// Reader for C3D marker files (the biomechanics binary format): header, parameter section,
// 3D point data; Intel, DEC (VAX) and MIPS processor types; integer and float storage (docs/io.md).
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
///   LABELS (LABELS2…), UNITS, DATA_START, FRAMES and ANALOG:USED, RATE, which take precedence
///   over the header. Every word, integer or float, is read in the processor's byte order
///   (MIPS: big-endian IEEE; DEC: VAX F floats).
/// * The parameter chain ends at a zero name length, a zero offset, or an offset leading outside
///   the section (whose end is the larger of its block count and the header's data start): a
///   Vicon 370 writes its last offset byte-swapped. Such an offset is noted in `warnings`.
/// * Frame size: 4 words a point plus ANALOG:USED × (ANALOG:RATE ÷ POINT:RATE) analog words
///   (the header's analog count without those parameters). Where the parameters and the header
///   disagree about the data start or the analog count and only the header's reading fits the
///   file's frames, that reading is used, with a warning.
/// * Storage: POINT:SCALE < 0 means IEEE/VAX floats (coordinates as stored), > 0 means int16 ×
///   scale. The 4th word of a point is its residual; residual < 0 marks a gap → NaN, and so does
///   a NaN or infinite coordinate (model outputs stored as points write missing samples so).
/// * Units: POINT:UNITS mm, cm, m, in → mm. Without the parameter options.mm_per_unit is used, else
///   mm (the C3D convention).
/// * Points with empty labels are named P<n> (1-based); so are all points of a header-only read.
///   Repeated labels are read and made unique by make_point_names_unique ("RKNE", "RKNE_2"),
///   with a warning naming the file and the labels.
/// * A file with fewer whole frames than its frame count says is read to its last whole frame,
///   with a warning.
/// Lenient case (strict throws ParseError with lenient_could_read = true; lenient reads and
/// warns): a missing or corrupt parameter section with an intact header (points read from the
/// header, the processor guessed by plausibility). Every read is bounds-checked; counts that
/// the file cannot hold are rejected before allocating. Errors carry the byte offset.
MotionClip parse_c3d(std::span<const std::uint8_t> bytes, const std::string& source_name,
                     const ReadOptions& options, std::vector<std::string>& warnings);

/// Reads a C3D file (see parse_c3d). Throws IoError if it cannot be opened.
MotionClip read_c3d(const std::filesystem::path& path, const ReadOptions& options,
                    std::vector<std::string>& warnings);

}  // namespace duet
