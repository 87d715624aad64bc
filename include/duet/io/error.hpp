// The small family of exceptions every duet stage throws for user errors (bad files, bad
// options, impossible numerics). The CLI maps each kind to an exit code and one clear line.
// Programmer errors are assertions, not these. See STYLE.md "Errors".
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace duet {

/// Base of every error duet reports to a user. what() is the complete one-line message.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where in a file a parse error was found: a 1-based line (text formats) or a 0-based byte
/// offset (binary formats). At most one of the two is set.
struct FileLocation {
  std::optional<std::int64_t> line = std::nullopt;
  std::optional<std::int64_t> byte_offset = std::nullopt;

  static FileLocation at_line(std::int64_t line_number) { return {line_number, std::nullopt}; }
  static FileLocation at_byte(std::int64_t offset) { return {std::nullopt, offset}; }
  static FileLocation nowhere() { return {std::nullopt, std::nullopt}; }
};

/// A file that could not be read as its format requires. The message names the file, the
/// place and what was expected; lenient_could_read says whether `--lenient` would read it.
class ParseError : public Error {
 public:
  ParseError(std::string path, FileLocation where, std::string expected,
             bool lenient_could_read = false);
  const std::string& path() const { return path_; }
  const FileLocation& where() const { return where_; }
  const std::string& expected() const { return expected_; }
  bool lenient_could_read() const { return lenient_could_read_; }

 private:
  std::string path_;
  FileLocation where_;
  std::string expected_;
  bool lenient_could_read_;
};

/// An input whose sizes do not match what is needed (points, dimensions, frames).
class DimensionError : public Error {
 public:
  DimensionError(const std::string& what, std::int64_t expected, std::int64_t got);
  std::int64_t expected() const { return expected_; }
  std::int64_t got() const { return got_; }

 private:
  std::int64_t expected_;
  std::int64_t got_;
};

/// An option or parameter outside its valid range; the message lists every problem found.
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// The one way options report what is wrong with them (Ceres-style validate()): every problem
/// collected, each "<field> must be …, got …", thrown together as one InvalidArgument
/// "<what>: <problem>; <problem>". Nothing is thrown when `problems` is empty. The command line
/// rewrites the field names as its flags (cli's with_flag_names).
void throw_problems(const std::string& what, const std::vector<std::string>& problems);

/// A computation that cannot proceed on the given data (e.g. fewer frames than states); the
/// message says which state, frame or quantity.
class NumericalError : public Error {
 public:
  using Error::Error;
};

/// A file or device that could not be opened, read or written.
class IoError : public Error {
 public:
  using Error::Error;
};

}  // namespace duet
