// Outputs written to a temporary name and renamed into place: a finished write replaces the
// target, a failed one leaves the target as it was and no temporary file behind.
#include "duet/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "duet/io/error.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

namespace fs = std::filesystem;

std::string contents(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(WriteFileAtomically, AFinishedWriteReplacesTheTarget) {
  test::TempDir dir;
  const fs::path target = dir / "out.csv";
  write_file_atomically(target, [](std::ostream& out) { out << "old\n"; });
  EXPECT_EQ(contents(target), "old\n");
  write_file_atomically(target, [](std::ostream& out) { out << "a,b\n1,2\n"; });
  EXPECT_EQ(contents(target), "a,b\n1,2\n");
  EXPECT_EQ(entries(dir.path()), 1u);  // no temporary left beside it
  // Binary mode writes the bytes as given.
  write_file_atomically(
      target, [](std::ostream& out) { out.write("\0\r\n\xff", 4); }, true);
  EXPECT_EQ(contents(target), std::string("\0\r\n\xff", 4));
}

TEST(WriteFileAtomically, AFailedWriteLeavesTheTargetAndNoTemporary) {
  test::TempDir dir;
  const fs::path target = dir / "model.json";
  write_file_atomically(target, [](std::ostream& out) { out << "{\"kept\": true}"; });
  EXPECT_THROW(write_file_atomically(target,
                                     [](std::ostream& out) {
                                       out << "{\"half";
                                       throw std::runtime_error("the writer failed");
                                     }),
               std::runtime_error);
  EXPECT_EQ(contents(target), "{\"kept\": true}");
  EXPECT_EQ(entries(dir.path()), 1u);
  // A stream that fails (the writer sets failbit) is an IoError naming the target.
  try {
    write_file_atomically(target, [](std::ostream& out) { out.setstate(std::ios::failbit); });
    FAIL() << "a failed stream was committed";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("model.json"), std::string::npos) << e.what();
  }
  EXPECT_EQ(contents(target), "{\"kept\": true}");
  EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(WriteFileAtomically, AnUnwritableFolderIsAnIoError) {
  test::TempDir dir;
  EXPECT_THROW(write_file_atomically(dir / "missing" / "out.csv", [](std::ostream&) {}), IoError);
  EXPECT_EQ(entries(dir.path()), 0u);
}

TEST(AtomicOutputPath, CommitRenamesAndOtherwiseTheTemporaryGoes) {
  test::TempDir dir;
  const fs::path target = dir / "video.avi";
  {
    AtomicOutputPath out(target);
    EXPECT_EQ(out.target(), target);
    EXPECT_EQ(out.temporary().parent_path(), target.parent_path());
    EXPECT_EQ(out.temporary().extension(), ".avi");  // writers pick their format by it
    EXPECT_NE(out.temporary(), target);
    std::ofstream(out.temporary()) << "frames";
    out.commit();
  }
  EXPECT_EQ(contents(target), "frames");
  {
    AtomicOutputPath out(target);
    fs::create_directories(out.temporary() / "inner");  // a folder output, abandoned
    std::ofstream(out.temporary() / "inner" / "f.png") << "x";
  }
  EXPECT_EQ(contents(target), "frames");
  EXPECT_EQ(entries(dir.path()), 1u);
  // Two outputs for one target at once get different temporaries.
  AtomicOutputPath first(target), second(target);
  EXPECT_NE(first.temporary(), second.temporary());
  // Committing with nothing written is an IoError naming the target.
  EXPECT_THROW(first.commit(), IoError);
}

}  // namespace
}  // namespace duet
