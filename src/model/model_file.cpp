#include "duet/model/model_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"

namespace duet {
namespace {

constexpr std::string_view kMagic = "DUET-MODEL";
constexpr std::string_view kChecksumPrefix = "checksum fnv1a64 ";

std::int64_t line_of_offset(std::string_view text, std::size_t offset) {
  const std::size_t end = std::min(offset, text.size());
  return 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(end), '\n');
}

// JSON has no NaN or infinity (nlohmann would print null and lose them); a model may hold
// −∞ (a log-probability of an impossible transition), so non-finite values travel as strings.
nlohmann::json number_to_json(double value) {
  if (std::isfinite(value)) return value;
  if (std::isnan(value)) return "nan";
  return value > 0 ? "inf" : "-inf";
}

double number_from_json(const nlohmann::json& j, const std::string& where,
                        const std::string& source) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const auto& s = j.get_ref<const std::string&>();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
  }
  throw ParseError(source, {}, fmt::format("{}: expected a number, got {}", where, j.dump()));
}

std::string checksum_hex(std::uint64_t value) { return fmt::format("{:016x}", value); }

}  // namespace

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

void write_model_file(const std::filesystem::path& path, const std::string& kind,
                      const nlohmann::json& body) {
  if (kind.empty() || kind.find_first_of(" \t\r\n") != std::string::npos) {
    throw InvalidArgument(fmt::format("model kind must be one word, got '{}'", kind));
  }
  // nlohmann prints doubles with the shortest representation that parses back to the same
  // value, so the text round-trips exactly (model_file_test checks it).
  std::string text = fmt::format("{} {} {}\n", kMagic, kModelFormatVersion, kind);
  text += body.dump(1);
  text += '\n';
  const std::string checksum_line =
      fmt::format("{}{}\n", kChecksumPrefix, checksum_hex(fnv1a64(text)));
  write_file_atomically(
      path, [&](std::ostream& out) { out << text << checksum_line; }, /*binary=*/true);
}

ModelFileContents read_model_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot open model file", name));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError(fmt::format("{}: read failed", name));

  // Line 1: the magic, version and kind. Checked before the checksum: a file of another
  // version may frame its contents differently, and saying "version 2" is the useful message.
  const std::size_t first_newline = text.find('\n');
  const std::string_view first_line = std::string_view(text).substr(
      0, first_newline == std::string::npos ? text.size() : first_newline);
  std::istringstream header{std::string(first_line)};
  std::string magic;
  std::string version_text;
  ModelFileContents contents;
  header >> magic >> version_text >> contents.kind;
  if (magic != kMagic) {
    throw ParseError(name, FileLocation{.line = 1},
                     fmt::format("not a duet model file (expected '{} <version> <kind>' on the "
                                 "first line)",
                                 kMagic));
  }
  const auto [end, error] = std::from_chars(
      version_text.data(), version_text.data() + version_text.size(), contents.version);
  if (error != std::errc{} || end != version_text.data() + version_text.size() ||
      contents.kind.empty()) {
    throw ParseError(name, FileLocation{.line = 1},
                     fmt::format("malformed model header '{}' (expected '{} <version> <kind>')",
                                 first_line, kMagic));
  }
  if (contents.version != kModelFormatVersion) {
    throw ParseError(name, FileLocation{.line = 1},
                     fmt::format("model format version {}; this duet reads version {}",
                                 contents.version, kModelFormatVersion));
  }
  if (first_newline == std::string::npos) {
    throw ParseError(name, FileLocation{.line = 2},
                     "truncated model file: nothing after the header line");
  }

  // Last line: the checksum of everything before it.
  if (text.empty() || text.back() != '\n') {
    throw ParseError(name, FileLocation{.line = line_of_offset(text, text.size())},
                     "truncated model file: it does not end with a complete checksum line");
  }
  const std::size_t last_start = text.rfind('\n', text.size() - 2) + 1;
  const std::string_view last_line =
      std::string_view(text).substr(last_start, text.size() - 1 - last_start);
  const std::int64_t last_line_number = line_of_offset(text, last_start);
  if (last_start <= first_newline || !last_line.starts_with(kChecksumPrefix)) {
    throw ParseError(name, FileLocation{.line = last_line_number},
                     fmt::format("truncated model file: expected the last line to be '{}<16 "
                                 "hex digits>'",
                                 kChecksumPrefix));
  }
  const std::string_view stored = last_line.substr(kChecksumPrefix.size());
  const std::string_view covered = std::string_view(text).substr(0, last_start);
  const std::string computed = checksum_hex(fnv1a64(covered));
  if (stored.size() != 16 || stored.find_first_not_of("0123456789abcdef") != std::string::npos) {
    throw ParseError(name, FileLocation{.line = last_line_number},
                     "malformed checksum line (expected 16 lower-case hex digits)");
  }
  if (stored != computed) {
    throw ParseError(name, FileLocation{.line = last_line_number},
                     fmt::format("checksum mismatch: the file is corrupted (stored {}, contents "
                                 "hash to {})",
                                 stored, computed));
  }

  const std::string_view json_text =
      covered.substr(first_newline + 1, covered.size() - first_newline - 1);
  try {
    contents.body = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ParseError(name, FileLocation{.line = line_of_offset(text, first_newline + 1 + e.byte)},
                     fmt::format("malformed JSON in model body: {}", e.what()));
  } catch (const nlohmann::json::exception& e) {
    // Well-formed but unrepresentable, e.g. a number beyond double's range (out_of_range 406).
    throw ParseError(name, FileLocation{.line = line_of_offset(text, first_newline + 1)},
                     fmt::format("malformed JSON in model body: {}", e.what()));
  }
  return contents;
}

nlohmann::json matrix_to_json(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  nlohmann::json data = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) data.push_back(number_to_json(m(r, c)));
  }
  return {{"rows", m.rows()}, {"cols", m.cols()}, {"data", std::move(data)}};
}

Eigen::MatrixXd matrix_from_json(const nlohmann::json& j, const std::string& where,
                                 const std::string& source) {
  const auto bad = [&](const std::string& what) {
    return ParseError(source, {}, fmt::format("{}: {}", where, what));
  };
  if (!j.is_object() || !j.contains("rows") || !j.contains("cols") || !j.contains("data")) {
    throw bad("expected a matrix {\"rows\", \"cols\", \"data\"}");
  }
  const auto& rows = j.at("rows");
  const auto& cols = j.at("cols");
  const auto& data = j.at("data");
  if (!rows.is_number_integer() || !cols.is_number_integer() || rows.get<std::int64_t>() < 0 ||
      cols.get<std::int64_t>() < 0) {
    throw bad("expected non-negative integer \"rows\" and \"cols\"");
  }
  const auto r = rows.get<Eigen::Index>();
  const auto c = cols.get<Eigen::Index>();
  // rows × cols must not overflow (4294967296 × 4294967296 would be undefined behaviour), and a
  // product above what "data" holds is wrong whatever it is.
  if (!data.is_array() || (c != 0 && r > static_cast<Eigen::Index>(data.size()) / c) ||
      static_cast<Eigen::Index>(data.size()) != r * c) {
    throw bad(fmt::format("expected \"data\" to hold rows × cols = {} × {} numbers", r, c));
  }
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index i = 0; i < r * c; ++i) {
    m(i / c, i % c) = number_from_json(data[static_cast<std::size_t>(i)],
                                       fmt::format("{}[{}]", where, i), source);
  }
  return m;
}

nlohmann::json vector_to_json(const Eigen::Ref<const Eigen::VectorXd>& v) {
  nlohmann::json data = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) data.push_back(number_to_json(v(i)));
  return data;
}

nlohmann::json values_or_null_json(const std::vector<double>& values) {
  nlohmann::json out = nlohmann::json::array();
  for (const double v : values) out.push_back(std::isfinite(v) ? nlohmann::json(v) : nullptr);
  return out;
}

Eigen::VectorXd vector_from_json(const nlohmann::json& j, const std::string& where,
                                 const std::string& source) {
  if (!j.is_array()) {
    throw ParseError(source, {}, fmt::format("{}: expected an array of numbers", where));
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) {
    v(static_cast<Eigen::Index>(i)) =
        number_from_json(j[i], fmt::format("{}[{}]", where, i), source);
  }
  return v;
}

}  // namespace duet
