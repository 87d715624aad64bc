// Background subtraction for the tracker's silhouettes (thesis §5.3.4): Horprasert,
// Harwood & Davis (1999), "A statistical approach for real-time robust background subtraction
// and shadow detection", and OpenCV's MOG2 behind the same interface for comparison.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace duet {

/// The four classes of Horprasert et al.: background B, foreground F, shadowed background S
/// (same chromaticity, darker), highlighted background H (same chromaticity, brighter).
enum class PixelClass : std::uint8_t { background = 0, foreground = 1, shadow = 2, highlight = 3 };

/// What the training frames show: only the empty scene, or a scene with people moving through
/// it (every frame of vtest.avi has people) — then robust statistics are used (median, MAD).
enum class TrainingFrames { background_only, with_foreground };

/// Morphological clean-up of a silhouette: an opening (removes specks smaller than the disc) then
/// a closing (fills holes). Radii in pixels of elliptical structuring elements; 0 switches a
/// step off.
struct MaskCleanup {
  int open_radius_px = 1;
  int close_radius_px = 2;
  /// Every problem ("open radius must be ≥ 0 px, got −1").
  std::vector<std::string> problems() const;
};

/// A background model. Frames are 8-bit BGR images (CV_8UC3), all of the training size.
/// classify() gives a CV_8UC1 image of PixelClass values; silhouette() a CV_8UC1 mask that is
/// 255 on foreground and 0 elsewhere (shadow and highlight count as background), cleaned up.
/// The `cv::Mat&` overloads reuse the caller's buffers (no allocation once sized).
class BackgroundSubtractor {
 public:
  virtual ~BackgroundSubtractor() = default;
  virtual std::string name() const = 0;
  /// Throws InvalidArgument (no frames, wrong type) or DimensionError (sizes differ).
  virtual void train(const std::vector<cv::Mat>& frames, TrainingFrames kind) = 0;
  /// Not const: adaptive models (MOG2) learn from every frame they classify.
  virtual void classify(const cv::Mat& frame, cv::Mat& classes) = 0;
  /// 255 where classify() says foreground, before clean-up. Overridden where it can be fused.
  virtual void foreground_mask(const cv::Mat& frame, cv::Mat& mask);

  cv::Mat classify(const cv::Mat& frame);
  void silhouette(const cv::Mat& frame, cv::Mat& mask);
  cv::Mat silhouette(const cv::Mat& frame);

  MaskCleanup cleanup;

 protected:
  cv::Mat scratch_classes_;
  cv::Mat scratch_morphology_;
};

/// Options of HorprasertBackground; the paper's symbols in brackets.
struct HorprasertOptions {
  /// Fraction of training pixels that must come out background [r]; fixes τ_CD, τ_α1, τ_α2.
  double detection_rate = 0.999;
  /// A pixel darker than this fraction of the expected brightness is foreground whatever its
  /// chromaticity [τ_αlo, here on the raw α so that it means "darker than a shadow can make"].
  double alpha_low = 0.35;
  /// Background pixels dimmer than this (grey levels, mean of the channels) skip the τ_αlo test:
  /// their α is noise.
  double dark_background_level = 20.0;
  /// Floors: per-channel spread s (grey levels; compressed video has s ≈ 0 on flat areas),
  /// brightness-distortion RMS a, chromaticity-distortion RMS b (units of s).
  double min_spread = 2.0;
  double min_alpha_rms = 0.01;
  double min_cd_rms = 0.5;
  /// With TrainingFrames::with_foreground, training samples whose normalised |α̂| or CD̂ exceed
  /// this are taken for people passing by and left out of the threshold histograms.
  double outlier_limit = 10.0;
  /// Every problem: the detection rate outside (0.5, 1), alpha low outside [0, 1), a floor or
  /// the outlier limit ≤ 0.
  std::vector<std::string> problems() const;
  void validate() const;  ///< throws InvalidArgument listing every problem
};

/// Thresholds chosen in training, on the normalised distortions α̂ = (α − 1)/a and CD̂ = CD/b.
struct HorprasertThresholds {
  double cd = 0.0;        ///< τ_CD: CD̂ above → foreground
  double alpha_hi = 0.0;  ///< τ_α1 (> 0): α̂ above → highlight
  double alpha_lo = 0.0;  ///< τ_α2 (< 0): α̂ below → shadow
};

/// Horprasert's statistical colour model. Per pixel i and channel c: expected colour E_i,c and
/// spread s_i,c; for a colour I, brightness distortion α = Σ I_c E_c/s_c² / Σ (E_c/s_c)² and
/// chromaticity distortion CD = ‖(I − αE)/s‖; a_i, b_i their RMS (α − 1 and CD) over training.
/// Classification: F if CD̂ > τ_CD or α < τ_αlo; else B if τ_α2 < α̂ < τ_α1; else S if α̂ < 0;
/// else H. Per-pixel constants are folded at training time into 10 floats a pixel so that a
/// frame costs one pass over contiguous memory.
class HorprasertBackground : public BackgroundSubtractor {
 public:
  explicit HorprasertBackground(HorprasertOptions options = {});
  std::string name() const override { return "horprasert"; }
  void train(const std::vector<cv::Mat>& frames, TrainingFrames kind) override;
  using BackgroundSubtractor::classify;
  void classify(const cv::Mat& frame, cv::Mat& classes) override;
  void foreground_mask(const cv::Mat& frame, cv::Mat& mask) override;

  bool trained() const { return !constants_.empty(); }
  const HorprasertThresholds& thresholds() const { return thresholds_; }
  /// E as an 8-bit BGR image (the learnt background; useful for compositing).
  const cv::Mat& expected_image() const { return expected_; }
  const HorprasertOptions& options() const { return options_; }

 private:
  template <bool kClasses>
  void run(const cv::Mat& frame, cv::Mat& out) const;

  HorprasertOptions options_;
  HorprasertThresholds thresholds_;
  cv::Size size_;
  cv::Mat expected_;
  std::vector<float> constants_;  // kFloatsPerPixel per pixel, row-major pixel order
};

/// Options of Mog2Background (OpenCV's names; see cv::BackgroundSubtractorMOG2).
struct Mog2Options {
  int history = 500;
  double var_threshold = 16.0;
  bool detect_shadows = true;
  /// Learning rate while classifying: −1 lets OpenCV choose (1/history), 0 freezes the model.
  double learning_rate = -1.0;
  /// Every problem: history < 1, a variance threshold ≤ 0, a learning rate outside [0, 1] other
  /// than −1.
  std::vector<std::string> problems() const;
  void validate() const;  ///< throws InvalidArgument listing every problem
};

/// Zivkovic's adaptive Gaussian mixture (cv::createBackgroundSubtractorMOG2): classes are
/// background, foreground and shadow (MOG2 reports no highlights).
class Mog2Background : public BackgroundSubtractor {
 public:
  explicit Mog2Background(Mog2Options options = {});
  ~Mog2Background() override;
  std::string name() const override { return "mog2"; }
  void train(const std::vector<cv::Mat>& frames, TrainingFrames kind) override;
  using BackgroundSubtractor::classify;
  void classify(const cv::Mat& frame, cv::Mat& classes) override;
  void foreground_mask(const cv::Mat& frame, cv::Mat& mask) override;

 private:
  struct Impl;
  Mog2Options options_;
  std::unique_ptr<Impl> impl_;
};

/// Per-pixel, per-channel median of 8-bit frames (same size and type): the background of a
/// scene that always has someone in it.
cv::Mat temporal_median(const std::vector<cv::Mat>& frames);

/// "horprasert" or "mog2" with default options; InvalidArgument otherwise.
std::unique_ptr<BackgroundSubtractor> make_background_subtractor(const std::string& method);

/// Which background model, with its options, and what it is trained on: what `duet silhouettes`,
/// `duet track` and the Python module share, so they share defaults and bounds.
struct BackgroundModelOptions {
  std::string method = "horprasert";  ///< "horprasert" or "mog2"
  HorprasertOptions horprasert;
  Mog2Options mog2;
  MaskCleanup cleanup;
  /// Background-only footage to train on (up to `background_frames` frames spread over it);
  /// empty: a robust fit to `median_frames` frames spread over the footage itself, people and
  /// all (a temporal median needs at least 3).
  std::filesystem::path background;
  int median_frames = 50;
  int background_frames = 200;
  /// Every problem, each starting with its field ("median frames must be ≥ 3, got 1"; the
  /// chosen method's options as "horprasert: …" or "mog2: …").
  std::vector<std::string> problems() const;
  void validate() const;  ///< throws InvalidArgument listing every problem
};

/// The model the options name, trained on their background footage or else on `footage`
/// (TrainingFrames::with_foreground). Throws InvalidArgument (bad options) and the readers'
/// IoError / ParseError.
std::unique_ptr<BackgroundSubtractor> trained_background(const BackgroundModelOptions& options,
                                                         const std::filesystem::path& footage);

/// Precision and recall of a 0/255 `mask` against a 0/255 `truth` (non-zero = foreground).
struct MaskScore {
  double precision = 0.0;
  double recall = 0.0;
  double iou = 0.0;
};
MaskScore score_mask(const cv::Mat& mask, const cv::Mat& truth);

}  // namespace duet
