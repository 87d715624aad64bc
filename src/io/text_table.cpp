#include "duet/io/text_table.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "duet/io/error.hpp"

namespace duet::text_table {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t'; }

// Drops one leading '+' (from_chars takes '-' only); a sign after it makes no number.
bool strip_plus(std::string_view& field) {
  if (field.empty() || field.front() != '+') return true;
  field.remove_prefix(1);
  return field.empty() || (field.front() != '+' && field.front() != '-');
}

}  // namespace

std::vector<Line> split_lines(std::string_view text) {
  std::vector<Line> lines;
  std::int64_t number = 1;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find_first_of("\r\n", start);
    if (end == std::string_view::npos) {
      lines.push_back({number, text.substr(start)});
      break;
    }
    lines.push_back({number++, text.substr(start, end - start)});
    start = end + 1;
    if (text[end] == '\r' && start < text.size() && text[start] == '\n') ++start;
  }
  return lines;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line, char separator) {
  std::vector<std::string_view> fields;
  if (separator == ' ') {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && is_blank(line[i])) ++i;
      if (i == line.size()) break;
      std::size_t j = i;
      while (j < line.size() && !is_blank(line[j])) ++j;
      fields.push_back(line.substr(i, j - i));
      i = j;
    }
    return fields;
  }
  std::size_t start = 0;
  while (true) {
    std::size_t end = line.find(separator, start);
    if (end == std::string_view::npos) {
      fields.push_back(line.substr(start));
      return fields;
    }
    fields.push_back(line.substr(start, end - start));
    start = end + 1;
  }
}

NumberStatus parse_number(std::string_view field, double& value) {
  field = trim(field);
  if (!strip_plus(field) || field.empty()) return NumberStatus::kNotANumber;
  const char* end = field.data() + field.size();
  double parsed = 0.0;
  const auto result = std::from_chars(field.data(), end, parsed, std::chars_format::general);
  if (result.ptr != end) return NumberStatus::kNotANumber;
  if (result.ec == std::errc::result_out_of_range) {
    // from_chars leaves the value unset; strtod tells underflow (a writer's 0) from overflow.
    const std::string copy(field);
    parsed = std::strtod(copy.c_str(), nullptr);
    if (std::abs(parsed) < 1.0) {
      value = 0.0;
      return NumberStatus::kOk;
    }
    value = parsed;
    return NumberStatus::kNotFinite;
  }
  if (result.ec != std::errc()) return NumberStatus::kNotANumber;
  value = parsed;
  return std::isfinite(parsed) ? NumberStatus::kOk : NumberStatus::kNotFinite;
}

bool parse_double(std::string_view field, double& value) {
  double parsed = 0.0;
  if (parse_number(field, parsed) != NumberStatus::kOk) return false;
  value = parsed;
  return true;
}

std::optional<double> finite_number(std::string_view field) {
  double value = 0.0;
  if (parse_number(field, value) != NumberStatus::kOk) return std::nullopt;
  return value;
}

std::optional<std::int64_t> parse_integer(std::string_view field) {
  field = trim(field);
  if (!strip_plus(field) || field.empty()) return std::nullopt;
  std::int64_t value = 0;
  const char* end = field.data() + field.size();
  const auto result = std::from_chars(field.data(), end, value);
  if (result.ec != std::errc() || result.ptr != end) return std::nullopt;
  return value;
}

bool is_missing(std::string_view field) {
  field = trim(field);
  if (field.empty()) return true;
  if (field.front() == '-' || field.front() == '+') field.remove_prefix(1);
  if (field.size() != 3) return false;
  auto lower = [](char c) { return static_cast<char>(c | 0x20); };
  return lower(field[0]) == 'n' && lower(field[1]) == 'a' && lower(field[2]) == 'n';
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw IoError(fmt::format("{}: cannot open for reading", path.string()));
  std::ostringstream contents;
  contents << stream.rdbuf();
  if (stream.bad()) throw IoError(fmt::format("{}: read failed", path.string()));
  return std::move(contents).str();
}

}  // namespace duet::text_table
