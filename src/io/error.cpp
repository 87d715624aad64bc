#include "duet/io/error.hpp"

#include <fmt/format.h>

namespace duet {
namespace {

std::string format_parse_error(const std::string& path, const FileLocation& where,
                               const std::string& expected, bool lenient_could_read) {
  std::string place;
  if (where.line) {
    place = fmt::format(":{}", *where.line);
  } else if (where.byte_offset) {
    place = fmt::format(" (byte offset {})", *where.byte_offset);
  }
  std::string message = fmt::format("{}{}: {}", path, place, expected);
  if (lenient_could_read) {
    message += " (--lenient can read this file)";
  }
  return message;
}

}  // namespace

ParseError::ParseError(std::string path, FileLocation where, std::string expected,
                       bool lenient_could_read)
    : Error(format_parse_error(path, where, expected, lenient_could_read)),
      path_(std::move(path)),
      where_(where),
      expected_(std::move(expected)),
      lenient_could_read_(lenient_could_read) {}

void throw_problems(const std::string& what, const std::vector<std::string>& problems) {
  if (problems.empty()) return;
  std::string message = what + ": ";
  for (std::size_t i = 0; i < problems.size(); ++i) message += (i == 0 ? "" : "; ") + problems[i];
  throw InvalidArgument(message);
}

DimensionError::DimensionError(const std::string& what, std::int64_t expected, std::int64_t got)
    : Error(fmt::format("{}: expected {}, got {}", what, expected, got)),
      expected_(expected),
      got_(got) {}

}  // namespace duet
