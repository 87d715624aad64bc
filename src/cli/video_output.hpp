// Writing videos a user can play (SPEC §7 "Output MP4"): H.264 (avc1) where OpenCV's video back
// end has it, else MPEG-4 Part 2 (mp4v), else Motion-JPEG in <stem>.avi; written to a temporary
// name and renamed on commit(), so a failed run leaves no partial video.
#pragma once
#include <filesystem>
#include <memory>
#include <opencv2/videoio.hpp>
#include <string>

#include "duet/io/atomic_file.hpp"

namespace duet::cli {

class VideoOutput {
 public:
  /// Opens the first codec that works; throws IoError naming the file when none does.
  VideoOutput(const std::filesystem::path& out, double fps, cv::Size size);
  void write(const cv::Mat& frame) { writer_.write(frame); }
  /// Closes the file and renames it into place.
  void commit();
  const std::string& fourcc() const { return fourcc_; }
  std::string codec_name() const;  ///< "H.264", "MPEG-4 Part 2" or "Motion-JPEG"
  const std::filesystem::path& path() const { return path_->target(); }

 private:
  std::unique_ptr<AtomicOutputPath> path_;
  cv::VideoWriter writer_;
  std::string fourcc_;
};

}  // namespace duet::cli
