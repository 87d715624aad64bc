// Horprasert, Harwood & Davis (1999) background subtraction (thesis §5.3.4), plus the
// pieces every BackgroundSubtractor shares (silhouette clean-up, temporal median, scoring).
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "duet/io/error.hpp"
#include "duet/vision/background.hpp"
#include "duet/vision/video_io.hpp"

namespace duet {
namespace {

// Per-pixel layout of HorprasertBackground::constants_ (all float):
//   w[3]  α = Σ w_c I_c                       (w_c = (E_c/s_c²) / Σ (E_c/s_c)²)
//   p[3]  Σ (p_c I_c)² − (q α)² = (CD / (b τ_CD))²   (p_c = 1/(s_c b τ_CD))
//   q     ‖E/s‖ / (b τ_CD)
//   lo hi the background band of α: 1 + τ_α2 a, 1 + τ_α1 a
//   dark  τ_αlo, or −1 (never) on dark background pixels
constexpr int kFloatsPerPixel = 10;

// MAD → σ for a Gaussian; median of CD → its RMS when CD is the length of a 2-D isotropic
// Gaussian residual (Rayleigh: RMS/median = √2 / √(2 ln 2)).
constexpr double kMadToSigma = 1.4826;
constexpr double kCdMedianToRms = 1.2011;

void check_frames(const std::vector<cv::Mat>& frames, const std::string& who) {
  if (frames.empty()) throw InvalidArgument(who + ": no training frames");
  for (std::size_t j = 0; j < frames.size(); ++j) {
    if (frames[j].type() != CV_8UC3) {
      throw InvalidArgument(fmt::format("{}: frame {} is not 8-bit BGR (CV_8UC3)", who, j));
    }
    if (frames[j].size() != frames[0].size()) {
      throw DimensionError(fmt::format("{}: width × height of frame {}", who, j),
                           static_cast<std::int64_t>(frames[0].total()),
                           static_cast<std::int64_t>(frames[j].total()));
    }
  }
}

double median_in_place(std::vector<double>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  double m = *mid;
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), mid));
  return m;
}

// A fixed-bin histogram for quantiles of the normalised distortions: 1/128 bins are far finer
// than any threshold needs, and out-of-range samples go to the end bins.
class Histogram {
 public:
  Histogram(double lo, double hi, int bins) : lo_(lo), hi_(hi), counts_(bins, 0) {}
  void add(double x) {
    const double f = (x - lo_) / (hi_ - lo_) * static_cast<double>(counts_.size());
    const auto bin =
        static_cast<std::ptrdiff_t>(std::clamp(f, 0.0, static_cast<double>(counts_.size() - 1)));
    ++counts_[static_cast<std::size_t>(bin)];
    ++total_;
  }
  /// Smallest bin edge below which at least `fraction` of the samples lie.
  double quantile(double fraction) const {
    const double target = fraction * static_cast<double>(total_);
    double cumulative = 0.0;
    for (std::size_t k = 0; k < counts_.size(); ++k) {
      cumulative += static_cast<double>(counts_[k]);
      if (cumulative >= target) {
        return lo_ + (hi_ - lo_) * static_cast<double>(k + 1) / static_cast<double>(counts_.size());
      }
    }
    return hi_;
  }
  std::int64_t total() const { return total_; }

 private:
  double lo_, hi_;
  std::vector<std::int64_t> counts_;
  std::int64_t total_ = 0;
};

}  // namespace

// --- the shared part of every BackgroundSubtractor ----------------------------------------------

void BackgroundSubtractor::foreground_mask(const cv::Mat& frame, cv::Mat& mask) {
  classify(frame, scratch_classes_);
  cv::compare(scratch_classes_, static_cast<int>(PixelClass::foreground), mask, cv::CMP_EQ);
}

cv::Mat BackgroundSubtractor::classify(const cv::Mat& frame) {
  cv::Mat classes;
  classify(frame, classes);
  return classes;
}

void BackgroundSubtractor::silhouette(const cv::Mat& frame, cv::Mat& mask) {
  foreground_mask(frame, mask);
  auto disc = [](int radius) {
    return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
  };
  if (cleanup.open_radius_px > 0) {
    cv::morphologyEx(mask, scratch_morphology_, cv::MORPH_OPEN, disc(cleanup.open_radius_px));
    std::swap(mask, scratch_morphology_);
  }
  if (cleanup.close_radius_px > 0) {
    cv::morphologyEx(mask, scratch_morphology_, cv::MORPH_CLOSE, disc(cleanup.close_radius_px));
    std::swap(mask, scratch_morphology_);
  }
}

cv::Mat BackgroundSubtractor::silhouette(const cv::Mat& frame) {
  cv::Mat mask;
  silhouette(frame, mask);
  return mask;
}

cv::Mat temporal_median(const std::vector<cv::Mat>& frames) {
  if (frames.empty()) throw InvalidArgument("temporal_median: no frames");
  for (const auto& f : frames) {
    if (f.type() != frames[0].type() || f.size() != frames[0].size() || f.depth() != CV_8U) {
      throw InvalidArgument("temporal_median: frames must be 8-bit and of one size and type");
    }
  }
  cv::Mat out(frames[0].size(), frames[0].type());
  const int values_per_row = frames[0].cols * frames[0].channels();
  std::vector<std::uint8_t> samples(frames.size());
  for (int y = 0; y < out.rows; ++y) {
    std::uint8_t* dst = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < values_per_row; ++x) {
      for (std::size_t j = 0; j < frames.size(); ++j)
        samples[j] = frames[j].ptr<std::uint8_t>(y)[x];
      // The lower median for an even count: a value that occurs, so a static pixel stays exact.
      auto mid = samples.begin() + static_cast<std::ptrdiff_t>((samples.size() - 1) / 2);
      std::nth_element(samples.begin(), mid, samples.end());
      dst[x] = *mid;
    }
  }
  return out;
}

MaskScore score_mask(const cv::Mat& mask, const cv::Mat& truth) {
  if (mask.size() != truth.size() || mask.type() != CV_8UC1 || truth.type() != CV_8UC1) {
    throw InvalidArgument("score_mask: mask and truth must be CV_8UC1 images of one size");
  }
  const double both = cv::countNonZero(mask & truth);
  const double found = cv::countNonZero(mask);
  const double real = cv::countNonZero(truth);
  const double either = cv::countNonZero(mask | truth);
  MaskScore s;
  s.precision = found > 0 ? both / found : 1.0;
  s.recall = real > 0 ? both / real : 1.0;
  s.iou = either > 0 ? both / either : 1.0;
  return s;
}

std::unique_ptr<BackgroundSubtractor> make_background_subtractor(const std::string& method) {
  if (method == "horprasert") return std::make_unique<HorprasertBackground>();
  if (method == "mog2") return std::make_unique<Mog2Background>();
  throw InvalidArgument(
      fmt::format("unknown background method '{}' (expected horprasert or mog2)", method));
}

std::vector<std::string> MaskCleanup::problems() const {
  std::vector<std::string> out;
  if (open_radius_px < 0)
    out.push_back(fmt::format("open_radius_px must be ≥ 0, got {}", open_radius_px));
  if (close_radius_px < 0)
    out.push_back(fmt::format("close_radius_px must be ≥ 0, got {}", close_radius_px));
  return out;
}

std::vector<std::string> BackgroundModelOptions::problems() const {
  std::vector<std::string> out;
  if (method == "horprasert") {
    for (const std::string& p : horprasert.problems()) out.push_back("horprasert: " + p);
  } else if (method == "mog2") {
    for (const std::string& p : mog2.problems()) out.push_back("mog2: " + p);
  } else {
    out.push_back(fmt::format("method must be horprasert or mog2, got '{}'", method));
  }
  for (const std::string& p : cleanup.problems()) out.push_back("cleanup: " + p);
  if (background.empty() && median_frames < 3)
    out.push_back(fmt::format("median_frames must be ≥ 3, got {}", median_frames));
  if (!background.empty() && background_frames < 1)
    out.push_back(fmt::format("background_frames must be ≥ 1, got {}", background_frames));
  return out;
}

void BackgroundModelOptions::validate() const { throw_problems("background model", problems()); }

std::unique_ptr<BackgroundSubtractor> trained_background(const BackgroundModelOptions& options,
                                                         const std::filesystem::path& footage) {
  options.validate();
  std::unique_ptr<BackgroundSubtractor> model;
  if (options.method == "horprasert")
    model = std::make_unique<HorprasertBackground>(options.horprasert);
  else
    model = std::make_unique<Mog2Background>(options.mog2);
  model->cleanup = options.cleanup;
  if (options.background.empty())
    model->train(sample_frames(footage, options.median_frames), TrainingFrames::with_foreground);
  else
    model->train(sample_frames(options.background, options.background_frames),
                 TrainingFrames::background_only);
  return model;
}

// --- Horprasert
// -----------------------------------------------------------------------------------

std::vector<std::string> HorprasertOptions::problems() const {
  std::vector<std::string> out;
  if (!(detection_rate > 0.5 && detection_rate < 1.0))
    out.push_back(fmt::format("detection_rate must be in (0.5, 1), got {}", detection_rate));
  if (!(alpha_low >= 0.0 && alpha_low < 1.0))
    out.push_back(fmt::format("alpha_low must be in [0, 1), got {}", alpha_low));
  if (!(dark_background_level >= 0.0 && dark_background_level <= 255.0))
    out.push_back(
        fmt::format("dark_background_level must be in [0, 255], got {}", dark_background_level));
  const std::pair<const char*, double> floors[] = {{"min_spread", min_spread},
                                                   {"min_alpha_rms", min_alpha_rms},
                                                   {"min_cd_rms", min_cd_rms},
                                                   {"outlier_limit", outlier_limit}};
  for (const auto& [name, value] : floors)
    if (!(value > 0.0) || !std::isfinite(value))
      out.push_back(fmt::format("{} must be finite and > 0, got {}", name, value));
  return out;
}

void HorprasertOptions::validate() const { throw_problems("Horprasert options", problems()); }

HorprasertBackground::HorprasertBackground(HorprasertOptions options) : options_(options) {
  options_.validate();
}

void HorprasertBackground::train(const std::vector<cv::Mat>& frames, TrainingFrames kind) {
  check_frames(frames, "Horprasert training");
  const bool robust = kind == TrainingFrames::with_foreground;
  const std::size_t n = frames.size();
  size_ = frames[0].size();
  const std::size_t pixels = static_cast<std::size_t>(size_.area());
  expected_.create(size_, CV_8UC3);
  constants_.assign(pixels * kFloatsPerPixel, 0.0f);
  std::vector<double> alpha_rms(pixels);
  std::vector<std::uint8_t> dark(pixels);

  Histogram cd_hist(0.0, 64.0, 64 * 128);
  Histogram alpha_hist(-64.0, 64.0, 128 * 128);
  std::array<std::vector<double>, 3> channel;
  for (auto& c : channel) c.resize(n);
  std::vector<double> alpha(n), cd(n), work(n);

  // One loop over pixels: gather the pixel's N samples, estimate E and s (mean/std, or
  // median/MAD when people pass through), then α and CD of each sample, their RMS a and b, and
  // the normalised samples into the histograms that fix the thresholds.
  std::size_t i = 0;
  for (int y = 0; y < size_.height; ++y) {
    for (int x = 0; x < size_.width; ++x, ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        const std::uint8_t* px = frames[j].ptr<std::uint8_t>(y) + 3 * x;
        for (int c = 0; c < 3; ++c) channel[c][j] = px[c];
      }
      std::array<double, 3> e{}, s{};
      for (int c = 0; c < 3; ++c) {
        if (robust) {
          work = channel[c];
          e[c] = median_in_place(work);
          for (std::size_t j = 0; j < n; ++j) work[j] = std::abs(channel[c][j] - e[c]);
          s[c] = kMadToSigma * median_in_place(work);
        } else {
          double sum = 0.0, sum2 = 0.0;
          for (double v : channel[c]) sum += v;
          e[c] = sum / static_cast<double>(n);
          for (double v : channel[c]) sum2 += (v - e[c]) * (v - e[c]);
          s[c] = std::sqrt(sum2 / static_cast<double>(n));
        }
        s[c] = std::max(s[c], options_.min_spread);
      }
      std::array<double, 3> w{}, inv_s{};
      double norm2 = 0.0;
      for (int c = 0; c < 3; ++c) {
        inv_s[c] = 1.0 / s[c];
        norm2 += (e[c] * inv_s[c]) * (e[c] * inv_s[c]);
      }
      // An all-black expected colour has no brightness direction; α is then 0 for every colour
      // and the τ_αlo test is off (dark pixel), leaving CD to decide.
      norm2 = std::max(norm2, 1e-12);
      for (int c = 0; c < 3; ++c) w[c] = e[c] * inv_s[c] * inv_s[c] / norm2;
      for (std::size_t j = 0; j < n; ++j) {
        double a = 0.0;
        for (int c = 0; c < 3; ++c) a += w[c] * channel[c][j];
        double d2 = 0.0;
        for (int c = 0; c < 3; ++c) {
          const double r = (channel[c][j] - a * e[c]) * inv_s[c];
          d2 += r * r;
        }
        alpha[j] = a;
        cd[j] = std::sqrt(d2);
      }
      double a_rms = 0.0, b_rms = 0.0;
      if (robust) {
        for (std::size_t j = 0; j < n; ++j) work[j] = std::abs(alpha[j] - 1.0);
        a_rms = kMadToSigma * median_in_place(work);
        work = cd;
        b_rms = kCdMedianToRms * median_in_place(work);
      } else {
        for (std::size_t j = 0; j < n; ++j) {
          a_rms += (alpha[j] - 1.0) * (alpha[j] - 1.0);
          b_rms += cd[j] * cd[j];
        }
        a_rms = std::sqrt(a_rms / static_cast<double>(n));
        b_rms = std::sqrt(b_rms / static_cast<double>(n));
      }
      a_rms = std::max(a_rms, options_.min_alpha_rms);
      b_rms = std::max(b_rms, options_.min_cd_rms);
      for (std::size_t j = 0; j < n; ++j) {
        const double alpha_hat = (alpha[j] - 1.0) / a_rms;
        const double cd_hat = cd[j] / b_rms;
        if (robust &&
            (std::abs(alpha_hat) > options_.outlier_limit || cd_hat > options_.outlier_limit)) {
          continue;
        }
        alpha_hist.add(alpha_hat);
        cd_hist.add(cd_hat);
      }
      float* k = &constants_[i * kFloatsPerPixel];
      for (int c = 0; c < 3; ++c) {
        k[c] = static_cast<float>(w[c]);
        k[3 + c] = static_cast<float>(inv_s[c] / b_rms);
      }
      k[6] = static_cast<float>(std::sqrt(norm2) / b_rms);
      alpha_rms[i] = a_rms;
      dark[i] = (e[0] + e[1] + e[2]) / 3.0 < options_.dark_background_level;
      auto* out = expected_.ptr<std::uint8_t>(y) + 3 * x;
      for (int c = 0; c < 3; ++c) out[c] = cv::saturate_cast<std::uint8_t>(e[c]);
    }
  }
  if (cd_hist.total() == 0) {
    throw NumericalError(
        "Horprasert training: every training sample was an outlier; "
        "use more frames or TrainingFrames::background_only");
  }
  const double r = options_.detection_rate;
  thresholds_.cd = cd_hist.quantile(r);
  thresholds_.alpha_lo = std::min(alpha_hist.quantile(0.5 * (1.0 - r)), -1e-3);
  thresholds_.alpha_hi = std::max(alpha_hist.quantile(1.0 - 0.5 * (1.0 - r)), 1e-3);
  const double inv_tau_cd = 1.0 / thresholds_.cd;
  for (std::size_t p = 0; p < pixels; ++p) {
    float* k = &constants_[p * kFloatsPerPixel];
    for (int c = 3; c < 7; ++c) k[c] = static_cast<float>(k[c] * inv_tau_cd);
    k[7] = static_cast<float>(1.0 + thresholds_.alpha_lo * alpha_rms[p]);
    k[8] = static_cast<float>(1.0 + thresholds_.alpha_hi * alpha_rms[p]);
    k[9] = dark[p] ? -1.0f : static_cast<float>(options_.alpha_low);
  }
}

template <bool kClasses>
void HorprasertBackground::run(const cv::Mat& frame, cv::Mat& out) const {
  if (!trained()) throw InvalidArgument("Horprasert background: classify before train");
  if (frame.type() != CV_8UC3)
    throw InvalidArgument("Horprasert background: frame is not 8-bit BGR");
  if (frame.size() != size_) {
    throw DimensionError("Horprasert background: frame width × height",
                         static_cast<std::int64_t>(size_.area()),
                         static_cast<std::int64_t>(frame.total()));
  }
  out.create(size_, CV_8UC1);
  constexpr std::uint8_t kF = kClasses ? static_cast<std::uint8_t>(PixelClass::foreground) : 255;
  const float* k = constants_.data();
  for (int y = 0; y < size_.height; ++y) {
    const std::uint8_t* px = frame.ptr<std::uint8_t>(y);
    std::uint8_t* dst = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < size_.width; ++x, px += 3, k += kFloatsPerPixel) {
      const float i0 = px[0], i1 = px[1], i2 = px[2];
      const float alpha = k[0] * i0 + k[1] * i1 + k[2] * i2;
      const float u0 = k[3] * i0, u1 = k[4] * i1, u2 = k[5] * i2, v = k[6] * alpha;
      const float cd2 = u0 * u0 + u1 * u1 + u2 * u2 - v * v;  // (CD / (b τ_CD))²
      const bool foreground = cd2 > 1.0f || alpha < k[9];
      if constexpr (kClasses) {
        std::uint8_t c = static_cast<std::uint8_t>(PixelClass::background);
        if (foreground) {
          c = kF;
        } else if (alpha <= k[7]) {
          c = static_cast<std::uint8_t>(PixelClass::shadow);
        } else if (alpha >= k[8]) {
          c = static_cast<std::uint8_t>(PixelClass::highlight);
        }
        dst[x] = c;
      } else {
        dst[x] = foreground ? kF : 0;
      }
    }
  }
}

void HorprasertBackground::classify(const cv::Mat& frame, cv::Mat& classes) {
  run<true>(frame, classes);
}

void HorprasertBackground::foreground_mask(const cv::Mat& frame, cv::Mat& mask) {
  run<false>(frame, mask);
}

}  // namespace duet
