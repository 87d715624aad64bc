#include "video_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <vector>

#include "common.hpp"
#include "duet/io/error.hpp"

namespace duet::cli {

namespace fs = std::filesystem;

VideoOutput::VideoOutput(const fs::path& out, double fps, cv::Size size) {
  std::string ext = out.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::vector<std::string> choices;
  if (ext != ".avi") choices = {"avc1", "mp4v"};
  choices.emplace_back("MJPG");
  for (const auto& choice : choices) {
    const bool mjpeg = choice == "MJPG";
    const fs::path target = mjpeg && ext != ".avi" ? fs::path(out).replace_extension(".avi") : out;
    auto path = std::make_unique<AtomicOutputPath>(target);
    const int fourcc = cv::VideoWriter::fourcc(choice[0], choice[1], choice[2], choice[3]);
    if (writer_.open(path->temporary().string(), fourcc, fps, size, true) && writer_.isOpened()) {
      path_ = std::move(path);
      fourcc_ = choice;
      if (target != out)
        warn(fmt::format("no MP4 codec opened; wrote Motion-JPEG to {} instead of {}",
                         target.string(), out.string()));
      return;
    }
  }
  throw IoError(
      fmt::format("cannot open a video writer for {} (tried avc1, mp4v, MJPG)", out.string()));
}

void VideoOutput::commit() {
  writer_.release();
  path_->commit();
}

std::string VideoOutput::codec_name() const {
  if (fourcc_ == "avc1") return "H.264";
  if (fourcc_ == "mp4v") return "MPEG-4 Part 2";
  return "Motion-JPEG";
}

}  // namespace duet::cli
