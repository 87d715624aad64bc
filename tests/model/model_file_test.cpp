// The model file: exact round trip, and each broken file (another version, a flipped byte,
// truncation, not a model file, malformed JSON) gives a ParseError saying what is wrong.
#include "duet/model/model_file.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "duet/io/error.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

using test::read_text;
using test::TempDir;
using test::write_text;

nlohmann::json sample_body() {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> uniform(-1e3, 1e3);
  Eigen::MatrixXd m(3, 4);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = uniform(rng);
  m(0, 0) = 0.1;
  m(1, 1) = 1.0 / 3.0;
  m(2, 2) = 5e-324;  // the smallest subnormal
  m(2, 3) = -std::numeric_limits<double>::infinity();
  return {{"name", "test"},
          {"matrix", matrix_to_json(m)},
          {"vector", vector_to_json(Eigen::Vector3d(std::nextafter(1.0, 2.0), -0.0, 1e300))}};
}

std::string message_of(const std::filesystem::path& path) {
  try {
    read_model_file(path);
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no error";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(ModelFile, RoundTripIsBitExact) {
  TempDir dir;
  const nlohmann::json body = sample_body();
  write_model_file(dir / "m.duet", "hmm", body);
  const ModelFileContents back = read_model_file(dir / "m.duet");
  EXPECT_EQ(back.version, kModelFormatVersion);
  EXPECT_EQ(back.kind, "hmm");
  const Eigen::MatrixXd written = matrix_from_json(body["matrix"], "matrix");
  const Eigen::MatrixXd read = matrix_from_json(back.body["matrix"], "matrix");
  ASSERT_EQ(read.rows(), 3);
  ASSERT_EQ(read.cols(), 4);
  for (Eigen::Index i = 0; i < read.size(); ++i) {
    EXPECT_EQ(std::memcmp(&read.data()[i], &written.data()[i], sizeof(double)), 0) << i;
  }
  const Eigen::VectorXd v = vector_from_json(back.body["vector"], "vector");
  EXPECT_EQ(v(0), std::nextafter(1.0, 2.0));
  EXPECT_TRUE(std::signbit(v(1)));
  EXPECT_EQ(v(2), 1e300);
  EXPECT_EQ(back.body["name"], "test");
}

TEST(ModelFile, LayoutIsMagicJsonChecksum) {
  TempDir dir;
  write_model_file(dir / "m.duet", "hmm", {{"a", 1}});
  const std::string text = read_text(dir / "m.duet");
  EXPECT_TRUE(text.starts_with("DUET-MODEL 1 hmm\n"));
  const std::size_t last = text.rfind("checksum fnv1a64 ");
  ASSERT_NE(last, std::string::npos);
  EXPECT_EQ(text.substr(last + 17, 16), fmt::format("{:016x}", fnv1a64(text.substr(0, last))));
}

// Published FNV-1a 64 test vectors (Fowler, Noll, Vo reference code).
TEST(ModelFile, Fnv1a64KnownValues) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
}

TEST(ModelFile, AnotherVersionIsRefused) {
  TempDir dir;
  write_model_file(dir / "m.duet", "hmm", sample_body());
  std::string text = read_text(dir / "m.duet");
  text.replace(0, 12, "DUET-MODEL 2");
  write_text(dir / "m.duet", text);
  const std::string message = message_of(dir / "m.duet");
  EXPECT_TRUE(contains(message, "model format version 2; this duet reads version 1")) << message;
  EXPECT_TRUE(contains(message, "m.duet:1")) << message;
}

TEST(ModelFile, FlippedByteIsACorruptedFile) {
  TempDir dir;
  write_model_file(dir / "m.duet", "hmm", sample_body());
  std::string text = read_text(dir / "m.duet");
  const std::size_t at = text.find("0.1");
  ASSERT_NE(at, std::string::npos);
  text[at + 2] = '2';  // 0.1 → 0.2: still valid JSON, so only the checksum can tell
  write_text(dir / "m.duet", text);
  EXPECT_TRUE(contains(message_of(dir / "m.duet"), "checksum mismatch: the file is corrupted"));
}

class TruncatedModelFile : public ::testing::TestWithParam<double> {};
TEST_P(TruncatedModelFile, IsReportedAsTruncated) {
  TempDir dir;
  write_model_file(dir / "m.duet", "hmm", sample_body());
  const std::string text = read_text(dir / "m.duet");
  write_text(dir / "m.duet", text.substr(0, static_cast<std::size_t>(GetParam() * text.size())));
  EXPECT_TRUE(contains(message_of(dir / "m.duet"), "truncated")) << message_of(dir / "m.duet");
}
INSTANTIATE_TEST_SUITE_P(Fractions, TruncatedModelFile, ::testing::Values(0.5, 0.9, 0.99));

TEST(ModelFile, NotAModelFile) {
  TempDir dir;
  write_text(dir / "clip.bvh", "HIERARCHY\nROOT Hips\n");
  EXPECT_TRUE(contains(message_of(dir / "clip.bvh"), "not a duet model file"));
  write_text(dir / "empty", "");
  EXPECT_TRUE(contains(message_of(dir / "empty"), "not a duet model file"));
  EXPECT_THROW(read_model_file(dir / "missing"), IoError);
}

TEST(ModelFile, MatrixOfWrongShapeNamesTheKey) {
  nlohmann::json j = matrix_to_json(Eigen::Matrix2d::Identity());
  j["rows"] = 3;
  try {
    matrix_from_json(j, "hmm.transition", "m.duet");
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_TRUE(contains(e.what(), "hmm.transition")) << e.what();
    EXPECT_EQ(e.path(), "m.duet");
  }
  EXPECT_THROW(vector_from_json(nlohmann::json::array({1, "x"}), "v"), ParseError);
}

// Counts whose product overflows 64 bits (2³² × 2³² wraps to 0, which an empty "data" would
// match) are a ParseError; so are counts that hold more than "data" has.
TEST(ModelFile, MatrixCountsBeyondTheDataAreRefused) {
  const std::int64_t big = std::int64_t{1} << 32;
  for (const auto& [rows, cols] :
       {std::pair{big, big}, std::pair{big, std::int64_t{1}}, std::pair{std::int64_t{0}, big}}) {
    nlohmann::json j = {{"rows", rows}, {"cols", cols}, {"data", nlohmann::json::array()}};
    if (rows == 0) {
      EXPECT_EQ(matrix_from_json(j, "m").size(), 0);  // 0 × 2³² is empty, as "data" is
    } else {
      EXPECT_THROW(matrix_from_json(j, "m"), ParseError) << j.dump();
    }
  }
  const nlohmann::json two = {{"rows", 1}, {"cols", 2}, {"data", {1.0, 2.0}}};
  EXPECT_EQ(matrix_from_json(two, "m"), (Eigen::MatrixXd(1, 2) << 1.0, 2.0).finished());
}

}  // namespace
}  // namespace duet
