// Reading frames for the vision stage (docs/vision.md §Video): from a video file OpenCV can decode,
// or from a folder of images taken in name order. Errors name the file; nothing is silently
// skipped. Writing the videos every command makes (docs/vision.md §Video): one writer, one codec
// choice, written to a temporary name and renamed when complete.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace duet {

/// A sequential source of 8-bit BGR frames (grey images are converted to BGR), all one size.
/// Opening: a missing path → IoError; a file OpenCV cannot decode as video, or a folder with no
/// images → ParseError; an unreadable image inside a folder → ParseError naming it; an image of
/// another size → DimensionError.
class FrameSource {
 public:
  explicit FrameSource(const std::filesystem::path& path);
  ~FrameSource();
  FrameSource(FrameSource&&) noexcept;
  FrameSource& operator=(FrameSource&&) noexcept;

  /// Reads the next frame into `frame`; false at the end.
  bool read(cv::Mat& frame);
  /// Number of frames (a video's container count, which may be approximate), or −1 if unknown.
  long frame_count() const;
  /// Frames per second (the video's own rate; `folder_fps` for a folder of images).
  double fps() const;
  cv::Size size() const;
  /// Index of the next frame read() returns.
  long position() const;
  bool is_folder() const;
  const std::filesystem::path& path() const;

  double folder_fps = 30.0;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A video file written frame by frame. The codec follows the name: `.avi` Motion-JPEG, `.mkv`
/// FFV1 (lossless, for masks a program reads back), anything else MP4 — H.264 (avc1) where
/// OpenCV's back end has it, else MPEG-4 Part 2 (mp4v), else Motion-JPEG in `<stem>.avi`
/// (fell_back() then says so; the caller tells the user). Frames go to a temporary name; commit()
/// closes the file and renames it into place, and a writer destroyed uncommitted removes it, so
/// a failed run leaves no partial video.
class VideoFileWriter {
 public:
  /// `colour` false: frames are 8-bit grey. Throws IoError naming the file when no codec opens.
  VideoFileWriter(const std::filesystem::path& path, double fps, cv::Size size, bool colour = true);
  ~VideoFileWriter();
  VideoFileWriter(const VideoFileWriter&) = delete;
  VideoFileWriter& operator=(const VideoFileWriter&) = delete;

  /// One frame of the size given (8-bit BGR, or grey when not `colour`; a grey frame is
  /// converted for a colour video). Throws DimensionError for another size.
  void write(const cv::Mat& frame);
  /// Closes the file and renames it into place. Throws IoError when it is empty.
  void commit();
  long frames() const { return frames_; }
  const std::string& fourcc() const { return fourcc_; }
  std::string codec_name() const;  ///< "H.264", "MPEG-4 Part 2", "Motion-JPEG" or "FFV1"
  /// Where the video is (after commit()): the path asked for, or `<stem>.avi` after a fallback.
  const std::filesystem::path& path() const;
  /// No MP4 codec opened, so Motion-JPEG went to `<stem>.avi` instead of the path asked for.
  bool fell_back() const { return fell_back_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string fourcc_;
  cv::Size size_;
  bool colour_ = true;
  bool fell_back_ = false;
  long frames_ = 0;
};

/// The images OpenCV reads (by extension) in a folder, sorted by file name.
std::vector<std::filesystem::path> list_images(const std::filesystem::path& folder);

/// Up to `count` frames spread evenly over the whole source (reads it through once; every
/// ⌈total/count⌉-th frame). All frames if count ≤ 0.
std::vector<cv::Mat> sample_frames(const std::filesystem::path& path, int count);

}  // namespace duet
