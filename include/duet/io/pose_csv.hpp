// The pose CSV format that every duet command reads and writes (docs/io.md §Formats):
// a header `frame,time_s,<point>_x,<point>_y,<point>_z,…`, one row a frame, mm.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "duet/io/motion_file.hpp"

namespace duet {

/// Parses pose CSV text.
///
/// Header: exactly `frame,time_s` then, per point, `<name>_x,<name>_y,<name>_z` in that order
/// (names non-empty and unique). Rows: the frame number (0, 1, 2, … in order), the time in
/// seconds, then 3·P coordinates in millimetres. A coordinate written `nan` or left empty is
/// missing (a gap, NaN in the clip); inf and anything non-numeric are errors. CRLF is accepted.
///
/// fps: (frames − 1) / (last time − first time); snapped to the nearest multiple of 1e-6 when
/// within 1e-9 of it relatively, so rates written by format_pose_csv come back exactly. A
/// one-frame file has no rate: 30 fps is assumed, with a warning. Times must increase.
/// options.mm_per_unit (when set) scales the coordinates: the file is then not in mm.
///
/// Throws ParseError(source_name, line, what was expected). With options.lenient a cut-off
/// last row is dropped and frame numbers that are not 0, 1, 2, … are renumbered, each with a
/// warning; without it those throw with lenient_could_read() = true.
MotionClip parse_pose_csv(std::string_view text, const std::string& source_name,
                          const ReadOptions& options, std::vector<std::string>& warnings);

/// Reads a pose CSV file (see parse_pose_csv). Throws IoError when it cannot be read.
MotionClip read_pose_csv(const std::filesystem::path& path, const ReadOptions& options,
                         std::vector<std::string>& warnings);

/// The CSV text of a clip. Numbers are printed in their shortest form that reads back to the
/// same double, so parse_pose_csv(format_pose_csv(c)) reproduces c's positions bit for bit;
/// time_s of frame f is f / fps. Throws InvalidArgument for a clip breaking its invariants.
std::string format_pose_csv(const MotionClip& clip);
/// Writes format_pose_csv(clip) atomically.
void write_pose_csv(const std::filesystem::path& path, const MotionClip& clip);

/// The header line (with its newline), for writers that stream rows.
std::string format_pose_csv_header(const std::vector<std::string>& point_names);
/// One row (with its newline): `frame,time_s,x1,y1,z1,…` from a pose of 3·P values.
std::string format_pose_csv_row(Eigen::Index frame, double time_s,
                                const Eigen::Ref<const Eigen::VectorXd>& pose);

}  // namespace duet
