// Shared helpers for duet's tests: where the real data and the fixtures are, temporary folders.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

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

}  // namespace duet::test

/// Skips the test when the real data set is not present.
#define DUET_REQUIRE_DATA(relative)                                                       \
  do {                                                                                    \
    if (!std::filesystem::exists(::duet::test::data_dir() / (relative)))                  \
      GTEST_SKIP() << "real data not found: " << (::duet::test::data_dir() / (relative)); \
  } while (0)
