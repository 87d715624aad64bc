// Plain text motion: one line a frame of white-space separated numbers, laid out by a column
// spec (docs/io.md §Formats). Reads the hhi upper-body recordings, whose lines are
// `dt n x1 y1 z1 … xn yn zn`.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "duet/io/motion_clip.hpp"
#include "duet/io/motion_file.hpp"

namespace duet {

/// The default column spec: hhi's layout.
inline constexpr std::string_view kDefaultPointTextSpec = "dt n xyz*";

/// Parses point text.
///
/// Column spec grammar: tokens separated by spaces, one token per column (or columns), in order:
///   `dt`        seconds since the previous frame
///   `t`         time of the frame in seconds
///   `n`         the number of points on this line, checked against the xyz* triples
///   `skip`      a column that is ignored
///   `xyz:NAME`  one point named NAME (three columns x y z)
///   `xyz*`      the rest of the line as x y z triples (last token only; at most once)
/// At most one of `dt` and `t`. Without `n`, the number of `xyz*` triples is fixed by the
/// first data line. Point names: the `xyz:NAME` names in order, and for `xyz*` the entries
/// of `point_names` (whose count must match), else "p1", "p2", ….
///
/// Lines: blank lines and lines starting with '#' are skipped. Every line must have the same
/// number of fields. A coordinate "nan" is missing (a gap); inf and non-numbers are errors.
/// Coordinates are in mm unless options.mm_per_unit is set.
///
/// Frame rate: 1 / median interval (from `dt`, or from successive `t`). The frames are kept as
/// they are, so a clip whose intervals jitter (hhi: 19–54 ms around 33 ms) is only as uniform
/// as its median rate claims; a note in `warnings` gives the spread when it exceeds 1 %.
/// Without a time column 30 fps is assumed, with a warning.
///
/// Throws InvalidArgument for a bad spec or a point_names count that does not fit, and
/// ParseError(source_name, line, what was expected) for a bad line. A cut-off last line
/// (fewer fields than the others) throws with lenient_could_read() = true; options.lenient
/// drops it with a warning.
MotionClip parse_point_text(std::string_view text, const std::string& source_name,
                            const std::string& spec, const std::vector<std::string>& point_names,
                            const ReadOptions& options, std::vector<std::string>& warnings);

/// Reads a point text file; spec from options.column_spec, else kDefaultPointTextSpec.
/// Throws IoError when it cannot be read.
MotionClip read_point_text(const std::filesystem::path& path,
                           const std::vector<std::string>& point_names, const ReadOptions& options,
                           std::vector<std::string>& warnings);

}  // namespace duet
