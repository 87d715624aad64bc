// The format dispatcher: units, extensions, content sniffing, writers by extension.
#include "duet/io/motion_file.hpp"

#include <gtest/gtest.h>

#include "duet/io/error.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

TEST(MotionFile, LengthUnits) {
  EXPECT_EQ(parse_length_unit("mm"), 1.0);
  EXPECT_EQ(parse_length_unit("cm"), 10.0);
  EXPECT_EQ(parse_length_unit("m"), 1000.0);
  EXPECT_EQ(parse_length_unit("inch"), 25.4);
  EXPECT_EQ(parse_length_unit("cmu"), 56.444);  // README: 1 unit = 1/0.45 inch
  EXPECT_THROW(parse_length_unit("furlong"), InvalidArgument);
}

TEST(MotionFile, FormatFromExtension) {
  EXPECT_EQ(format_from_extension("a/b.BVH"), "bvh");
  EXPECT_EQ(format_from_extension("x.amc"), "amc");
  EXPECT_EQ(format_from_extension("x.c3d"), "c3d");
  EXPECT_EQ(format_from_extension("x.trc"), "trc");
  EXPECT_EQ(format_from_extension("x.csv"), "csv");
  EXPECT_EQ(format_from_extension("x.txt"), "text");
  EXPECT_EQ(format_from_extension("x.asf"), "");
}

MotionClip small_clip() {
  MotionClip clip;
  clip.point_names = {"a", "b"};
  clip.fps = 30;
  clip.positions_mm.resize(3, 6);
  clip.positions_mm << 1, 2, 3, 4, 5, 6, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 2, 3, 4, 5, 6, 7;
  return clip;
}

TEST(MotionFile, WritesAndReadsCsvAndTrc) {
  test::TempDir dir;
  for (const char* name : {"clip.csv", "clip.trc"}) {
    write_motion(dir / name, small_clip());
    const LoadedMotion loaded = read_motion(dir / name);
    EXPECT_EQ(loaded.format, format_from_extension(name));
    EXPECT_FALSE(loaded.skeletal.has_value());
    EXPECT_EQ(loaded.clip.point_names, small_clip().point_names);
    // TRC keeps 6 decimals; these values have at most one.
    EXPECT_LT((loaded.clip.positions_mm - small_clip().positions_mm).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(MotionFile, SniffsContent) {
  test::TempDir dir;
  // A pose CSV saved as .txt, and point text saved as .csv: the header decides.
  write_motion(dir / "pose.csv", small_clip());
  std::filesystem::copy_file(dir / "pose.csv", dir / "pose.txt");
  EXPECT_EQ(read_motion(dir / "pose.txt").format, "csv");
  test::write_text(dir / "points.csv", "0.04 1 1 2 3\n0.04 1 4 5 6\n");
  const LoadedMotion text = read_motion(dir / "points.csv");
  EXPECT_EQ(text.format, "text");
  EXPECT_EQ(text.clip.frames(), 2);
  std::filesystem::copy_file(dir / "pose.csv", dir / "noext");
  EXPECT_EQ(read_motion(dir / "noext").format, "csv");
  ReadOptions forced;
  forced.format = "text";
  forced.column_spec = "t xyz*";
  test::write_text(dir / "forced.dat", "0 1 2 3\n0.5 1 2 3\n");
  EXPECT_EQ(read_motion(dir / "forced.dat", forced).clip.fps, 2.0);
}

TEST(MotionFile, ErrorsNameThePath) {
  test::TempDir dir;
  EXPECT_THROW(read_motion(dir / "missing.csv"), IoError);
  EXPECT_THROW(write_motion(dir / "out.bvh", small_clip()), InvalidArgument);
  EXPECT_THROW(write_motion(dir / "out.xyz", small_clip()), InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir / "out.bvh"));
  test::write_text(dir / "junk.bin", "just some words");
  try {
    read_motion(dir / "junk.bin");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("junk.bin"), std::string::npos);
  }
}

// Bad read options are refused before the file is opened, every problem at once.
TEST(MotionFile, ReadOptionsListEveryProblem) {
  EXPECT_TRUE(ReadOptions{}.problems().empty());
  ReadOptions options;
  options.format = "BVH";  // names are case-insensitive
  EXPECT_TRUE(options.problems().empty());
  options.mm_per_unit = 0.0;
  options.format = "fbx";
  const std::vector<std::string> p = options.problems();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], "mm_per_unit must be finite and > 0, got 0");
  EXPECT_EQ(p[1], "format must be bvh, amc, c3d, trc, csv or text, got 'fbx'");
  test::TempDir dir;
  write_motion(dir / "clip.csv", small_clip());
  try {
    read_motion(dir / "clip.csv", options);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "read options: " + p[0] + "; " + p[1]);
  }
}

TEST(MotionFile, BvhGivesSkeletalAndJoints) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  const LoadedMotion loaded = read_motion(test::data_dir() / "cmu/18_01.bvh");
  EXPECT_EQ(loaded.format, "bvh");
  ASSERT_TRUE(loaded.skeletal.has_value());
  EXPECT_EQ(loaded.skeletal->skeleton.channel_count(), 96);
  EXPECT_EQ(loaded.clip.frames(), 304);
  EXPECT_EQ(loaded.clip.fps, 120.0);
  EXPECT_EQ(loaded.clip.point_names.front(), "Hips");
}

}  // namespace
}  // namespace duet
