// MOTChallenge ground truth: the fixture tests/data/mot/seq (gt/gt.txt beside ../seqinfo.ini, as
// MOTChallenge lays a sequence out) read value by value, and every kind of broken line failing
// with a ParseError that names the file and the line.
#include "duet/io/mot_truth.hpp"

#include <gtest/gtest.h>

#include <string>

#include "duet/io/error.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

TEST(MotTruthTest, ReadsTheFixtureAndTheFrameRateFromSeqinfoOneFolderUp) {
  const MotTruth truth = read_mot_truth(test::fixtures_dir() / "mot/seq/gt/gt.txt");
  ASSERT_EQ(truth.boxes.size(), 5u);
  ASSERT_TRUE(truth.fps.has_value());
  EXPECT_EQ(*truth.fps, 7.0);
  EXPECT_EQ(truth.person_ids(), (std::vector<long>{4, 7}));
  const MotBox& b = truth.boxes[1];  // 1,7,300.5,40,22.5,70,1,3,-4,0
  EXPECT_EQ(b.frame, 1);
  EXPECT_EQ(b.id, 7);
  EXPECT_EQ(b.left_px, 300.5);
  EXPECT_EQ(b.top_px, 40.0);
  EXPECT_EQ(b.width_px, 22.5);
  EXPECT_EQ(b.height_px, 70.0);
  EXPECT_FALSE(b.ignore);
  EXPECT_EQ(b.x, 3.0);
  EXPECT_EQ(b.y, -4.0);
  EXPECT_EQ(b.z, 0.0);
  EXPECT_EQ(b.line, 2);
  const std::vector<MotBox> four = truth.boxes_of(4);
  ASSERT_EQ(four.size(), 3u);
  EXPECT_EQ(four[0].frame, 1);
  EXPECT_EQ(four[2].frame, 3);
  EXPECT_TRUE(four[2].ignore);  // flag 0
  EXPECT_EQ(four[2].line, 5);   // the blank line 4 counts
  const std::vector<MotBox> seven = truth.boxes_of(7);
  ASSERT_EQ(seven.size(), 2u);
  EXPECT_EQ(seven[1].frame, 2);  // sorted by frame although it is the file's last line
  EXPECT_EQ(seven[1].x, 3.1);
}

TEST(MotTruthTest, WithoutSeqinfoThereIsNoRate) {
  test::TempDir dir;
  test::write_text(dir / "a/b/gt.txt", "1,1,0,0,10,20,1,0,0,0\n");
  EXPECT_FALSE(read_mot_truth(dir / "a/b/gt.txt").fps.has_value());
  test::write_text(dir / "a/b/seqinfo.ini", "[Sequence]\nframeRate = 12.5\n");
  EXPECT_EQ(read_mot_truth(dir / "a/b/gt.txt").fps, 12.5);
}

TEST(MotTruthTest, AcceptsCrlfAndWholeNumbersWrittenAsFloats) {
  const MotTruth t = parse_mot_truth("12.0,3,1e2,5.5,31,75,1,-4.5,-7,0\r\n", "x.txt");
  ASSERT_EQ(t.boxes.size(), 1u);
  EXPECT_EQ(t.boxes[0].frame, 12);
  EXPECT_EQ(t.boxes[0].left_px, 100.0);
}

struct BadLine {
  const char* text;
  long line;
  const char* says;
};

class MotTruthBadLineTest : public ::testing::TestWithParam<BadLine> {};

TEST_P(MotTruthBadLineTest, FailsNamingFileLineAndWhatWasExpected) {
  const BadLine& bad = GetParam();
  try {
    parse_mot_truth(bad.text, "seq/gt.txt");
    FAIL() << "read: " << bad.text;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), "seq/gt.txt");
    ASSERT_TRUE(e.where().line.has_value());
    EXPECT_EQ(*e.where().line, bad.line);
    EXPECT_NE(std::string(e.what()).find(bad.says), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("seq/gt.txt"), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Broken, MotTruthBadLineTest,
    ::testing::Values(BadLine{"1,1,0,0,10,20,1,0,0\n", 1, "10 comma-separated fields"},
                      BadLine{"1,1,0,0,10,20,1,0,0,0\n1,2,0,0,10,20,1,0,0,0,5\n", 2, "got 11"},
                      BadLine{"0,1,0,0,10,20,1,0,0,0\n", 1, "frame number ≥ 1"},
                      BadLine{"1.5,1,0,0,10,20,1,0,0,0\n", 1, "frame number"},
                      BadLine{"1,-1,0,0,10,20,1,0,0,0\n", 1, "person id"},
                      BadLine{"1,1,abc,0,10,20,1,0,0,0\n", 1, "bb_left"},
                      BadLine{"1,1,0,0,0,20,1,0,0,0\n", 1, "positive size"},
                      BadLine{"1,1,0,0,10,20,2,0,0,0\n", 1, "flag 0 (ignore) or 1"},
                      BadLine{"1,1,0,0,10,20,1,nan,0,0\n", 1, "for x"},
                      BadLine{"1,1,0,0,10,20,1,0,inf,0\n", 1, "for y"},
                      BadLine{"\n1,1,0,0,10,20,1,0,0,0\n1,1,5,5,10,20,1,0,0,0\n", 3,
                              "also on line 2"}));

TEST(MotTruthTest, EmptyTextHasNoBoxes) {
  EXPECT_THROW(parse_mot_truth("\n\n", "empty.txt"), ParseError);
}

TEST(MotSequenceInfoTest, ReadsTheKeysAndRejectsBadLines) {
  const MotSequenceInfo info = parse_mot_sequence_info(
      "\xEF\xBB\xBF[Sequence]\n; a comment\nname=PETS\nframeRate=7\nseqLength=795\n"
      "imWidth=768\nimHeight=576\n",
      "seqinfo.ini");
  EXPECT_EQ(info.frame_rate, 7.0);
  EXPECT_EQ(info.length, 795);
  EXPECT_EQ(info.width, 768);
  EXPECT_EQ(info.height, 576);
  EXPECT_FALSE(parse_mot_sequence_info("[Sequence]\nname=x\n", "s.ini").frame_rate.has_value());
  for (const char* bad : {"[Sequence]\nframeRate=0\n", "[Sequence]\nframeRate=fast\n",
                          "[Sequence]\nseqLength=2.5\n", "[Sequence\n", "[Sequence]\njunk\n"}) {
    try {
      parse_mot_sequence_info(bad, "s.ini");
      FAIL() << "read: " << bad;
    } catch (const ParseError& e) {
      EXPECT_EQ(e.path(), "s.ini");
      EXPECT_TRUE(e.where().line.has_value()) << bad;
    }
  }
}

}  // namespace
}  // namespace duet
