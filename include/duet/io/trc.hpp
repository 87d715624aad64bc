// Reader and writer for TRC marker files (PathFileType 4, the layout MotionBuilder imports and
// the thesis exported its markers in, thesis Appendix B).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "duet/io/motion_clip.hpp"
#include "duet/io/motion_file.hpp"

namespace duet {

/// Parses TRC text. Layout, tab-separated:
///   PathFileType 4 (X/Y/Z) <name>
///   DataRate CameraRate NumFrames NumMarkers Units OrigDataRate OrigDataStartFrame OrigNumFrames
///   <the eight values>
///   Frame# Time <marker 1> "" "" <marker 2> …      (each name spans its 3 columns)
///   "" "" X1 Y1 Z1 X2 …
///   (blank lines), then one row a frame: frame number, time in s, 3 coordinates a marker.
/// An empty coordinate is a gap (NaN). Units mm, cm, m (or options.mm_per_unit when the field
/// is empty) → mm; fps = DataRate. CRLF line ends and trailing empty fields are accepted.
/// Repeated marker names are read, made unique by make_point_names_unique ("RKNE", "RKNE_2"),
/// with a warning naming the file and the names.
/// Lenient cases (strict throws ParseError with lenient_could_read = true; lenient reads and
/// warns): commas instead of tabs, quoted fields, NumFrames disagreeing with the rows, rows with
/// missing trailing fields (gaps). Errors name the file and the line.
MotionClip parse_trc(std::string_view text, const std::string& source_name,
                     const ReadOptions& options, std::vector<std::string>& warnings);

MotionClip read_trc(const std::filesystem::path& path, const ReadOptions& options,
                    std::vector<std::string>& warnings);

/// The TRC text of a clip, in millimetres with 6 decimals (1 nm), times with 6 decimals, frames
/// numbered from 1, gaps (NaN coordinates) as empty fields. `file_name` goes in line 1.
/// Throws InvalidArgument for a clip breaking its invariants.
std::string format_trc(const MotionClip& clip, const std::string& file_name = "motion.trc");

/// Writes format_trc(clip) atomically (nothing is left behind on failure).
void write_trc(const std::filesystem::path& path, const MotionClip& clip);

}  // namespace duet
