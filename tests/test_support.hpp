// Shared helpers for duet's tests: where the real data and the fixtures are, temporary folders.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <initializer_list>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

namespace duet::test {

/// DUET_DATA, or ../shared/data from the source tree.
std::filesystem::path data_dir();
/// tests/data in the source tree (small fixtures made here).
std::filesystem::path fixtures_dir();
/// tests/reference in the source tree.
std::filesystem::path reference_dir();
/// The built duet executable.
std::filesystem::path duet_binary();

/// Runs `node tests/browser/<script> <args>` with the build's node_modules (playwright-core)
/// on NODE_PATH; returns the exit code and the output. Headless Debian Chromium is the browser.
int run_browser_check(const std::string& script, const std::string& args, std::string* output);

/// Whether run_browser_check can work here: node, the build's node_modules and /usr/bin/chromium.
bool browser_available();

/// A fresh empty folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// Writes text to a file (creating folders).
void write_text(const std::filesystem::path& path, const std::string& text);
std::string read_text(const std::filesystem::path& path);

/// Runs a shell command, returns its exit status; stdout+stderr go to *output if given.
int run_command(const std::string& command, std::string* output = nullptr);

// Command lines for the duet executable. These build by appending into one std::string: GCC 12
// warns falsely (-Wrestrict) on chains like "'" + string + "'" at -O3.

/// The path in single quotes, for a shell command line.
std::string quoted(const std::filesystem::path& path);
/// The built duet executable, quoted.
std::string duet();
/// `duet <arguments>` as a shell command line.
std::string duet_command(std::string_view arguments);
/// `duet <part> <part> …`: the parts joined by single spaces.
std::string duet_command(std::initializer_list<std::string> parts);
/// The command in a subshell with its standard error dropped: run_command appends 2>&1, which
/// would otherwise merge it into the output.
std::string stdout_only(std::string_view command);

/// Runs `duet <arguments>`; standard output and standard error together go to *output if given.
int run_text(const std::string& arguments, std::string* output = nullptr);
/// Runs `duet <arguments>`; only standard output goes to *output (standard error is dropped).
int run_stdout(const std::string& arguments, std::string* output);
/// Runs `duet <arguments>`; standard output to *out and standard error to *errors, apart.
int run_split(const std::string& arguments, std::string* out, std::string* errors);
/// Runs `duet <arguments>` with standard error dropped; on exit status 0 parses standard output
/// as JSON into `out`. Returns the exit status.
int run_json(const std::string& arguments, nlohmann::json& out);

}  // namespace duet::test

/// Skips the test when the real data set is not present.
#define DUET_REQUIRE_DATA(relative)                                                       \
  do {                                                                                    \
    if (!std::filesystem::exists(::duet::test::data_dir() / (relative)))                  \
      GTEST_SKIP() << "real data not found: " << (::duet::test::data_dir() / (relative)); \
  } while (0)
