// The text helpers every text reader shares (docs/io.md §Number grammar): lines, fields, and the
// one number grammar of BVH, ASF/AMC, TRC, pose CSV, point text, hhi annotations and
// MOTChallenge files, so that "+1" or "1e-400" means the same in every format.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace duet::text_table {

/// One line of a text file: its 1-based number and its text without the line end.
struct Line {
  std::int64_t number = 0;
  std::string_view text;
};
/// Splits text into lines (LF, CRLF or lone CR). A final line end does not start a new line.
std::vector<Line> split_lines(std::string_view text);
/// Splits a line at `separator` (',' for CSV) or, for separator == ' ', at runs of spaces and
/// tabs (leading and trailing white space ignored).
std::vector<std::string_view> split_fields(std::string_view line, char separator);
/// The text without leading and trailing spaces and tabs.
std::string_view trim(std::string_view s);

/// What parse_number found.
enum class NumberStatus {
  kOk,          ///< a finite number (an underflow to below the smallest double reads as 0)
  kNotANumber,  ///< empty, not a number, or trailing characters
  kNotFinite,   ///< nan, inf, infinity, or beyond double's range
};

/// The one number grammar: surrounding spaces and tabs allowed; at most one sign, '+' or '-';
/// then decimal digits with an optional point and an optional exponent (`1`, `-.5`, `+2.`,
/// `3e-4`). Hexadecimal, a second sign ("+-1"), and thousands separators are not numbers.
/// `value` is set for kOk, and for kNotFinite to the non-finite value read (±inf or nan).
NumberStatus parse_number(std::string_view field, double& value);
/// parse_number(field, value) == kOk.
bool parse_double(std::string_view field, double& value);
/// The finite number the field holds, or nothing (see parse_number).
std::optional<double> finite_number(std::string_view field);
/// A whole integer in the same grammar without point or exponent (`12`, `+3`, `-4`), or
/// nothing when it is not one or does not fit.
std::optional<std::int64_t> parse_integer(std::string_view field);
/// Whether the field spells a missing value: empty, "nan" (any case, optional sign).
bool is_missing(std::string_view field);

/// The contents of a file; throws IoError naming the path when it cannot be read.
std::string read_file(const std::filesystem::path& path);

}  // namespace duet::text_table
