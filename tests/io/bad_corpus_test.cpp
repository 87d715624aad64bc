// Every file of the broken-file corpus tests/data/bad/<format>/ must be refused with a
// ParseError that names the file (docs/io.md). Every file of tests/data/warn/<format>/
// breaks its format's standard in a way that can be read unambiguously (a file cut inside a
// frame, repeated marker names): it must read by default, with a warning that names the file.
// New files are picked up as they appear.
#include <gtest/gtest.h>

#include <algorithm>

#include "duet/io/asf_amc.hpp"
#include "duet/io/error.hpp"
#include "duet/io/motion_file.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

std::vector<std::filesystem::path> corpus(const char* folder = "bad") {
  std::vector<std::filesystem::path> files;
  const auto root = test::fixtures_dir() / folder;
  if (!std::filesystem::exists(root)) return files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    // A good skeleton that broken AMC files need beside them (bad/amc/07.asf) is support, not
    // corpus: only the .asf files under bad/asf/ are meant to be broken.
    const bool support =
        entry.path().extension() == ".asf" && entry.path().parent_path().filename() != "asf";
    if (entry.is_regular_file() && !support) {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

class BadCorpus : public ::testing::TestWithParam<std::filesystem::path> {};

TEST_P(BadCorpus, RefusedWithParseErrorNamingTheFile) {
  const std::filesystem::path& path = GetParam();
  std::vector<std::string> warnings;
  try {
    if (path.extension() == ".asf") {
      // read_motion reads motion, not skeletons: a broken skeleton goes to its own reader.
      double mm_per_unit = 1.0;
      read_asf(path, {}, warnings, &mm_per_unit);
    } else {
      read_motion(path);
    }
    FAIL() << "read without error: " << path;
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos) << e.what();
  }
}

std::string test_name(const ::testing::TestParamInfo<std::filesystem::path>& test_info) {
  std::string name =
      test_info.param.parent_path().filename().string() + "_" + test_info.param.filename().string();
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(Files, BadCorpus, ::testing::ValuesIn(corpus()), test_name);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(BadCorpus);

class WarnCorpus : public ::testing::TestWithParam<std::filesystem::path> {};

TEST_P(WarnCorpus, ReadByDefaultWithAWarningNamingTheFile) {
  const std::filesystem::path& path = GetParam();
  const LoadedMotion loaded = read_motion(path);
  EXPECT_GT(loaded.clip.frames(), 0);
  ASSERT_FALSE(loaded.warnings.empty()) << path;
  EXPECT_NE(loaded.warnings[0].find(path.filename().string()), std::string::npos)
      << loaded.warnings[0];
}

INSTANTIATE_TEST_SUITE_P(Files, WarnCorpus, ::testing::ValuesIn(corpus("warn")), test_name);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(WarnCorpus);

}  // namespace
}  // namespace duet
