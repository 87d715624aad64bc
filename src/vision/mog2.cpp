// OpenCV's MOG2 (Zivkovic 2004/2006) behind duet's BackgroundSubtractor interface (docs/vision.md).
#include <fmt/format.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "duet/io/error.hpp"
#include "duet/vision/background.hpp"

namespace duet {

struct Mog2Background::Impl {
  cv::Ptr<cv::BackgroundSubtractorMOG2> model;
  cv::Size size;
  cv::Mat raw;  // MOG2's own output: 0 background, 127 shadow, 255 foreground
};

namespace {

// MOG2's fixed output values (cv::BackgroundSubtractorMOG2::getShadowValue() defaults to 127).
constexpr int kMogForeground = 255;

void check_frame(const cv::Mat& frame, const cv::Size& size) {
  if (frame.type() != CV_8UC3) throw InvalidArgument("MOG2 background: frame is not 8-bit BGR");
  if (!size.empty() && frame.size() != size) {
    throw DimensionError("MOG2 background: frame width × height",
                         static_cast<std::int64_t>(size.area()),
                         static_cast<std::int64_t>(frame.total()));
  }
}

}  // namespace

std::vector<std::string> Mog2Options::problems() const {
  std::vector<std::string> out;
  if (history < 1) out.push_back(fmt::format("history must be ≥ 1, got {}", history));
  if (!(var_threshold > 0.0) || !std::isfinite(var_threshold))
    out.push_back(fmt::format("var_threshold must be finite and > 0, got {}", var_threshold));
  if (!(learning_rate == -1.0 || (learning_rate >= 0.0 && learning_rate <= 1.0)))
    out.push_back(fmt::format("learning_rate must be −1 or in [0, 1], got {}", learning_rate));
  return out;
}

void Mog2Options::validate() const { throw_problems("MOG2 options", problems()); }

Mog2Background::Mog2Background(Mog2Options options)
    : options_(options), impl_(std::make_unique<Impl>()) {
  options_.validate();
  impl_->model = cv::createBackgroundSubtractorMOG2(options_.history, options_.var_threshold,
                                                    options_.detect_shadows);
}

Mog2Background::~Mog2Background() = default;

void Mog2Background::train(const std::vector<cv::Mat>& frames, TrainingFrames /*kind*/) {
  // MOG2 is adaptive either way: people passing through become low-weight modes and fade.
  if (frames.empty()) throw InvalidArgument("MOG2 training: no training frames");
  impl_->size = frames[0].size();
  for (const auto& frame : frames) {
    check_frame(frame, impl_->size);
    impl_->model->apply(frame, impl_->raw, -1.0);
  }
}

void Mog2Background::foreground_mask(const cv::Mat& frame, cv::Mat& mask) {
  check_frame(frame, impl_->size);
  if (impl_->size.empty()) impl_->size = frame.size();
  impl_->model->apply(frame, impl_->raw, options_.learning_rate);
  cv::compare(impl_->raw, kMogForeground, mask, cv::CMP_EQ);
}

void Mog2Background::classify(const cv::Mat& frame, cv::Mat& classes) {
  check_frame(frame, impl_->size);
  if (impl_->size.empty()) impl_->size = frame.size();
  impl_->model->apply(frame, impl_->raw, options_.learning_rate);
  classes.create(frame.size(), CV_8UC1);
  const int shadow = impl_->model->getShadowValue();
  for (int y = 0; y < classes.rows; ++y) {
    const std::uint8_t* in = impl_->raw.ptr<std::uint8_t>(y);
    std::uint8_t* out = classes.ptr<std::uint8_t>(y);
    for (int x = 0; x < classes.cols; ++x) {
      out[x] = static_cast<std::uint8_t>(in[x] == kMogForeground ? PixelClass::foreground
                                         : in[x] == shadow       ? PixelClass::shadow
                                                                 : PixelClass::background);
    }
  }
}

}  // namespace duet
