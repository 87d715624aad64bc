// Frame sources: a video file through cv::VideoCapture, or a folder of images in name order.
#include "duet/vision/video_io.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <set>

#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"

namespace duet {
namespace {

bool is_image_name(const std::filesystem::path& p) {
  static const std::set<std::string> kExtensions{".png",  ".jpg", ".jpeg", ".bmp", ".tif",
                                                 ".tiff", ".ppm", ".pgm",  ".pbm", ".webp"};
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return kExtensions.count(ext) > 0;
}

// Every frame handed out is 8-bit BGR, whatever the file stored.
void to_bgr8(cv::Mat& frame) {
  if (frame.depth() != CV_8U) {
    cv::Mat converted;
    const double scale = frame.depth() == CV_16U ? 1.0 / 257.0 : 1.0;
    frame.convertTo(converted, CV_8U, scale);
    frame = converted;
  }
  if (frame.channels() == 1) {
    cv::cvtColor(frame, frame, cv::COLOR_GRAY2BGR);
  } else if (frame.channels() == 4) {
    cv::cvtColor(frame, frame, cv::COLOR_BGRA2BGR);
  }
}

}  // namespace

std::vector<std::filesystem::path> list_images(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> images;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.is_regular_file() && is_image_name(entry.path())) images.push_back(entry.path());
  }
  std::sort(images.begin(), images.end(), [](const auto& a, const auto& b) {
    return a.filename().string() < b.filename().string();
  });
  return images;
}

struct FrameSource::Impl {
  std::filesystem::path path;
  bool folder = false;
  std::vector<std::filesystem::path> images;
  cv::VideoCapture capture;
  cv::Mat pending;  // the first frame, read at open to learn the size and prove decoding works
  bool has_pending = false;
  cv::Size size;
  long position = 0;
  long count = -1;
  double fps = 0.0;

  cv::Mat read_image(std::size_t index) const {
    const auto& file = images[index];
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
    if (image.empty()) throw ParseError(file.string(), {}, "an image OpenCV can read");
    to_bgr8(image);
    return image;
  }
};

FrameSource::FrameSource(const std::filesystem::path& path) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.path = path;
  if (!std::filesystem::exists(path))
    throw IoError(fmt::format("{}: no such file or folder", path.string()));
  if (std::filesystem::is_directory(path)) {
    s.folder = true;
    s.images = list_images(path);
    if (s.images.empty()) {
      throw ParseError(path.string(), {}, "a folder holding images (png, jpg, …); found none");
    }
    s.count = static_cast<long>(s.images.size());
    s.pending = s.read_image(0);
  } else {
    if (!s.capture.open(path.string())) {
      throw ParseError(path.string(), {}, "a video OpenCV can decode (could not open it)");
    }
    if (!s.capture.read(s.pending) || s.pending.empty()) {
      throw ParseError(path.string(), FileLocation{},
                       "a video OpenCV can decode (no frame could be read)");
    }
    to_bgr8(s.pending);
    const double n = s.capture.get(cv::CAP_PROP_FRAME_COUNT);
    s.count = n > 0 ? static_cast<long>(n) : -1;
    s.fps = s.capture.get(cv::CAP_PROP_FPS);
  }
  s.has_pending = true;
  s.size = s.pending.size();
}

FrameSource::~FrameSource() = default;
FrameSource::FrameSource(FrameSource&&) noexcept = default;
FrameSource& FrameSource::operator=(FrameSource&&) noexcept = default;

bool FrameSource::read(cv::Mat& frame) {
  Impl& s = *impl_;
  if (s.has_pending) {
    frame = s.pending;
    s.pending = cv::Mat();
    s.has_pending = false;
  } else if (s.folder) {
    if (s.position >= s.count) return false;
    frame = s.read_image(static_cast<std::size_t>(s.position));
  } else {
    if (!s.capture.read(frame) || frame.empty()) return false;
    to_bgr8(frame);
  }
  if (frame.size() != s.size) {
    const std::string where = s.folder ? s.images[static_cast<std::size_t>(s.position)].string()
                                       : fmt::format("{} frame {}", s.path.string(), s.position);
    throw DimensionError(fmt::format("{}: width × height (the first frame is {}×{}, this is {}×{})",
                                     where, s.size.width, s.size.height, frame.cols, frame.rows),
                         static_cast<std::int64_t>(s.size.area()),
                         static_cast<std::int64_t>(frame.total()));
  }
  ++s.position;
  return true;
}

long FrameSource::frame_count() const { return impl_->count; }
double FrameSource::fps() const { return impl_->folder ? folder_fps : impl_->fps; }
cv::Size FrameSource::size() const { return impl_->size; }
long FrameSource::position() const { return impl_->position; }
bool FrameSource::is_folder() const { return impl_->folder; }
const std::filesystem::path& FrameSource::path() const { return impl_->path; }

std::vector<cv::Mat> sample_frames(const std::filesystem::path& path, int count) {
  long total = FrameSource(path).frame_count();
  if (total <= 0) {
    // Unknown container count: count by decoding once.
    FrameSource counter(path);
    cv::Mat scratch;
    total = 0;
    while (counter.read(scratch)) ++total;
  }
  const long stride = count > 0 ? std::max<long>(1, (total + count - 1) / count) : 1;
  FrameSource source(path);
  std::vector<cv::Mat> frames;
  cv::Mat frame;
  for (long index = 0; source.read(frame); ++index) {
    if (index % stride == 0) frames.push_back(frame.clone());
    if (count > 0 && static_cast<long>(frames.size()) >= count) break;
  }
  return frames;
}

struct VideoFileWriter::Impl {
  std::unique_ptr<AtomicOutputPath> path;
  cv::VideoWriter writer;
  cv::Mat converted;
};

VideoFileWriter::VideoFileWriter(const std::filesystem::path& path, double fps, cv::Size size,
                                 bool colour)
    : impl_(std::make_unique<Impl>()), size_(size), colour_(colour) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::vector<std::string> choices;
  if (ext == ".mkv") {
    choices = {"FFV1"};
  } else {
    if (ext != ".avi") choices = {"avc1", "mp4v"};
    choices.emplace_back("MJPG");
  }
  for (const auto& choice : choices) {
    const bool moved = choice == "MJPG" && ext != ".avi";
    const std::filesystem::path target =
        moved ? std::filesystem::path(path).replace_extension(".avi") : path;
    auto out = std::make_unique<AtomicOutputPath>(target);
    const int fourcc = cv::VideoWriter::fourcc(choice[0], choice[1], choice[2], choice[3]);
    if (impl_->writer.open(out->temporary().string(), fourcc, fps, size, colour) &&
        impl_->writer.isOpened()) {
      impl_->path = std::move(out);
      fourcc_ = choice;
      fell_back_ = moved;
      return;
    }
  }
  throw IoError(fmt::format("cannot open a video writer for {} (tried {})", path.string(),
                            fmt::join(choices, ", ")));
}

VideoFileWriter::~VideoFileWriter() = default;

void VideoFileWriter::write(const cv::Mat& frame) {
  if (frame.size() != size_)
    throw DimensionError(
        fmt::format("{}: frame {} is {}×{}, the video {}×{}", impl_->path->target().string(),
                    frames_, frame.cols, frame.rows, size_.width, size_.height),
        static_cast<std::int64_t>(size_.area()), static_cast<std::int64_t>(frame.size().area()));
  const cv::Mat* out = &frame;
  if (colour_ && frame.channels() == 1) {
    cv::cvtColor(frame, impl_->converted, cv::COLOR_GRAY2BGR);
    out = &impl_->converted;
  } else if (!colour_ && frame.channels() == 3) {
    cv::cvtColor(frame, impl_->converted, cv::COLOR_BGR2GRAY);
    out = &impl_->converted;
  }
  impl_->writer.write(*out);
  ++frames_;
}

void VideoFileWriter::commit() {
  impl_->writer.release();
  const auto& temporary = impl_->path->temporary();
  if (!std::filesystem::exists(temporary) || std::filesystem::file_size(temporary) == 0)
    throw IoError(
        fmt::format("the video writer left no file for {}", impl_->path->target().string()));
  impl_->path->commit();
}

std::string VideoFileWriter::codec_name() const {
  if (fourcc_ == "avc1") return "H.264";
  if (fourcc_ == "mp4v") return "MPEG-4 Part 2";
  if (fourcc_ == "FFV1") return "FFV1";
  return "Motion-JPEG";
}

const std::filesystem::path& VideoFileWriter::path() const { return impl_->path->target(); }

}  // namespace duet
