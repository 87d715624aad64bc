// The model file format (docs/model.md §Model files): versioned, self-describing, checksummed,
// written atomically.
// Layout: line 1 "DUET-MODEL <format version> <kind>", then one JSON document (every parameter,
// numbers printed to round-trip exactly), then a last line "checksum fnv1a64 <16 hex digits>"
// over everything before that line. Models (eigenspace, HMMs, dual, combined) convert themselves
// to and from JSON with the helpers below; this module only frames, checks and names errors.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace duet {

inline constexpr int kModelFormatVersion = 1;

/// Writes `body` as a model file of the given kind ("hmm", "dual", "combined", …). Atomic.
void write_model_file(const std::filesystem::path& path, const std::string& kind,
                      const nlohmann::json& body);

struct ModelFileContents {
  int version = 0;
  std::string kind;
  nlohmann::json body;
};
/// Reads and verifies a model file: ParseError (naming the file) for a wrong magic, another
/// format version, a checksum mismatch (corrupted), or malformed JSON.
ModelFileContents read_model_file(const std::filesystem::path& path);

/// Matrices as {"rows": r, "cols": c, "data": [row-major values]}; vectors as plain arrays.
nlohmann::json matrix_to_json(const Eigen::Ref<const Eigen::MatrixXd>& m);
/// `where` names the key for error messages ("hmm.transition"). Throws ParseError on bad shape.
Eigen::MatrixXd matrix_from_json(const nlohmann::json& j, const std::string& where,
                                 const std::string& source = "model");
nlohmann::json vector_to_json(const Eigen::Ref<const Eigen::VectorXd>& v);
Eigen::VectorXd vector_from_json(const nlohmann::json& j, const std::string& where,
                                 const std::string& source = "model");

/// Values for a chart: NaN and ±∞ become null, which a line chart draws as a gap.
nlohmann::json values_or_null_json(const std::vector<double>& values);

/// 64-bit FNV-1a of a byte string.
std::uint64_t fnv1a64(std::string_view bytes);

}  // namespace duet
