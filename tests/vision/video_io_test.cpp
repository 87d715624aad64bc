// Frame sources: folders in name order, videos, and clear errors for unreadable input; the one
// video writer: codec by name, frames read back, nothing left behind uncommitted.
#include "duet/vision/video_io.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "duet/io/error.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

TEST(FrameSource, FolderIsReadInNameOrderAsBgr) {
  test::TempDir dir;
  // Written out of order; one grey image, which must come back as 3-channel.
  cv::imwrite((dir / "frame_2.png").string(), cv::Mat(4, 6, CV_8UC3, cv::Scalar(2, 2, 2)));
  cv::imwrite((dir / "frame_0.png").string(), cv::Mat(4, 6, CV_8UC3, cv::Scalar(0, 0, 0)));
  cv::imwrite((dir / "frame_1.png").string(), cv::Mat(4, 6, CV_8UC1, cv::Scalar(1)));
  test::write_text(dir / "notes.txt", "not an image, not listed");
  FrameSource source(dir.path());
  EXPECT_TRUE(source.is_folder());
  EXPECT_EQ(source.frame_count(), 3);
  EXPECT_EQ(source.size(), cv::Size(6, 4));
  cv::Mat frame;
  for (int expected = 0; expected < 3; ++expected) {
    ASSERT_TRUE(source.read(frame));
    EXPECT_EQ(frame.type(), CV_8UC3);
    EXPECT_EQ(frame.at<cv::Vec3b>(0, 0)[0], expected);
  }
  EXPECT_FALSE(source.read(frame));
}

TEST(FrameSource, WrittenVideoReadsBack) {
  test::TempDir dir;
  const auto path = dir / "clip.avi";
  {
    cv::VideoWriter writer(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0,
                           cv::Size(64, 48));
    ASSERT_TRUE(writer.isOpened());
    for (int i = 0; i < 12; ++i)
      writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(20 * i, 100, 50)));
  }
  FrameSource source(path);
  EXPECT_FALSE(source.is_folder());
  EXPECT_EQ(source.size(), cv::Size(64, 48));
  EXPECT_DOUBLE_EQ(source.fps(), 25.0);
  cv::Mat frame;
  long n = 0;
  while (source.read(frame)) ++n;
  EXPECT_EQ(n, 12);
  const auto sampled = sample_frames(path, 4);  // stride ⌈12/4⌉ = 3: frames 0, 3, 6, 9
  ASSERT_EQ(sampled.size(), 4u);
  EXPECT_NEAR(sampled[1].at<cv::Vec3b>(10, 10)[0], 60, 4);  // MJPEG: a few levels of loss
}

TEST(FrameSource, UnreadableInputsAreClearErrors) {
  test::TempDir dir;
  EXPECT_THROW(FrameSource(dir / "missing.avi"), IoError);
  test::write_text(dir / "fake.avi", "this is not a video");
  try {
    FrameSource source(dir / "fake.avi");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), (dir / "fake.avi").string());
    EXPECT_NE(std::string(e.what()).find("video"), std::string::npos);
  }
  std::filesystem::create_directories(dir / "empty");
  EXPECT_THROW(FrameSource(dir / "empty"), ParseError);

  std::filesystem::create_directories(dir / "mixed");
  cv::imwrite((dir / "mixed/a.png").string(), cv::Mat(4, 6, CV_8UC3, cv::Scalar(1, 2, 3)));
  cv::imwrite((dir / "mixed/b.png").string(), cv::Mat(5, 6, CV_8UC3, cv::Scalar(1, 2, 3)));
  test::write_text(dir / "mixed/c.png", "broken");
  FrameSource mixed(dir / "mixed");
  cv::Mat frame;
  ASSERT_TRUE(mixed.read(frame));
  EXPECT_THROW(mixed.read(frame), DimensionError);  // b.png is 6×5, a.png 6×4

  std::filesystem::create_directories(dir / "broken");
  cv::imwrite((dir / "broken/a.png").string(), cv::Mat(4, 6, CV_8UC3, cv::Scalar(1, 2, 3)));
  test::write_text(dir / "broken/b.png", "broken");
  FrameSource broken(dir / "broken");
  ASSERT_TRUE(broken.read(frame));
  try {
    broken.read(frame);
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), (dir / "broken/b.png").string());
  }
}

TEST(FrameSource, VtestVideo) {
  DUET_REQUIRE_DATA("video/vtest.avi");
  FrameSource source(test::data_dir() / "video/vtest.avi");
  EXPECT_EQ(source.size(), cv::Size(768, 576));  // data/README.md
  EXPECT_DOUBLE_EQ(source.fps(), 10.0);
  EXPECT_EQ(source.frame_count(), 795);
}

// Frame i: a grey level of 10 i with a white square whose corner moves by i pixels.
cv::Mat numbered_frame(int i, int type) {
  cv::Mat frame(48, 64, type, cv::Scalar::all(10 * i));
  frame(cv::Rect(4 + i, 8, 16, 16)).setTo(cv::Scalar::all(255));
  return frame;
}

TEST(VideoFileWriter, LosslessGreyMkvReadsBackExactly) {
  test::TempDir dir;
  const auto path = dir / "masks.mkv";
  VideoFileWriter writer(path, 25.0, cv::Size(64, 48), false);
  EXPECT_EQ(writer.codec_name(), "FFV1");
  for (int i = 0; i < 6; ++i) writer.write(numbered_frame(i, CV_8UC1));
  EXPECT_FALSE(std::filesystem::exists(path));  // not before commit
  writer.commit();
  EXPECT_EQ(writer.frames(), 6);
  EXPECT_EQ(writer.path(), path);
  FrameSource source(path);
  cv::Mat frame, grey;
  for (int i = 0; i < 6; ++i) {
    ASSERT_TRUE(source.read(frame)) << i;
    cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
    EXPECT_EQ(cv::norm(grey, numbered_frame(i, CV_8UC1), cv::NORM_INF), 0.0) << i;
  }
  EXPECT_FALSE(source.read(frame));
}

TEST(VideoFileWriter, Mp4AndAviHoldEveryFrame) {
  for (const char* name : {"clip.mp4", "clip.avi"}) {
    test::TempDir dir;
    VideoFileWriter writer(dir / name, 30.0, cv::Size(64, 48));
    for (int i = 0; i < 9; ++i) writer.write(numbered_frame(i, CV_8UC3));
    writer.write(numbered_frame(9, CV_8UC1));  // grey into a colour video is converted
    writer.commit();
    FrameSource source(writer.path());
    EXPECT_EQ(source.size(), cv::Size(64, 48)) << name;
    cv::Mat frame;
    int n = 0;
    while (source.read(frame)) {
      // Lossy codecs: the square is still where frame n put it.
      EXPECT_GT(frame.at<cv::Vec3b>(16, 4 + n + 8)[1], 200) << name << " frame " << n;
      ++n;
    }
    EXPECT_EQ(n, 10) << name;
    if (std::string(name) == "clip.avi") {
      EXPECT_EQ(writer.codec_name(), "Motion-JPEG");
    }
  }
}

TEST(VideoFileWriter, UncommittedLeavesNothingAndAWrongSizeIsNamed) {
  test::TempDir dir;
  {
    VideoFileWriter writer(dir / "clip.mp4", 30.0, cv::Size(64, 48));
    writer.write(numbered_frame(0, CV_8UC3));
    try {
      writer.write(cv::Mat(10, 10, CV_8UC3, cv::Scalar::all(0)));
      FAIL() << "a 10×10 frame was accepted";
    } catch (const DimensionError& e) {
      EXPECT_NE(std::string(e.what()).find("clip.mp4"), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
}  // namespace duet
