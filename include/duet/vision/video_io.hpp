// Reading frames for the vision stage (SPEC §5): from a video file OpenCV can decode, or from a
// folder of images taken in name order. Errors name the file; nothing is silently skipped.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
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

/// The images OpenCV reads (by extension) in a folder, sorted by file name.
std::vector<std::filesystem::path> list_images(const std::filesystem::path& folder);

/// Up to `count` frames spread evenly over the whole source (reads it through once; every
/// ⌈total/count⌉-th frame). All frames if count ≤ 0.
std::vector<cv::Mat> sample_frames(const std::filesystem::path& path, int count);

}  // namespace duet
