// Background subtraction on synthetic frames with a known mask and a cast shadow.
#include "duet/vision/background.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "duet/io/error.hpp"

namespace duet {
namespace {

constexpr int kWidth = 160, kHeight = 120;
// Noise σ = 3 grey levels per channel: about what a decent camera shows on a static scene.
constexpr double kNoiseSigma = 3.0;

// A scene of 8×8-pixel blocks drawn from a palette none of whose chromaticities is near the
// object's magenta, so "differently coloured object" is true everywhere.
cv::Mat background_scene() {
  const cv::Vec3b palette[] = {
      {60, 120, 180}, {180, 160, 90}, {90, 200, 120}, {150, 150, 150}, {200, 110, 60}};
  cv::RNG rng(17);
  cv::Mat small(kHeight / 8, kWidth / 8, CV_8UC3);
  for (int y = 0; y < small.rows; ++y)
    for (int x = 0; x < small.cols; ++x) small.at<cv::Vec3b>(y, x) = palette[rng.uniform(0, 5)];
  cv::Mat scene;
  cv::resize(small, scene, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_NEAREST);
  return scene;
}

cv::Mat noisy(const cv::Mat& clean, cv::RNG& rng) {
  cv::Mat noise(clean.size(), CV_32FC3), out;
  rng.fill(noise, cv::RNG::NORMAL, 0.0, kNoiseSigma);
  cv::Mat f;
  clean.convertTo(f, CV_32FC3);
  f += noise;
  f.convertTo(out, CV_8UC3);  // saturating
  return out;
}

const cv::Rect kObject(20, 30, 40, 60);  // the person: magenta
const cv::Rect kShadow(90, 40, 50, 50);  // a cast shadow: the background at 60 % brightness

struct Scene {
  cv::Mat background, frame, object_truth, shadow_truth;
};

Scene make_scene(cv::RNG& rng) {
  Scene s;
  s.background = background_scene();
  cv::Mat clean = s.background.clone();
  clean(kObject).setTo(cv::Scalar(200, 30, 200));
  cv::Mat dark;
  s.background(kShadow).convertTo(dark, CV_8UC3, 0.6);
  dark.copyTo(clean(kShadow));
  s.frame = noisy(clean, rng);
  s.object_truth = cv::Mat::zeros(s.background.size(), CV_8UC1);
  s.object_truth(kObject).setTo(255);
  s.shadow_truth = cv::Mat::zeros(s.background.size(), CV_8UC1);
  s.shadow_truth(kShadow).setTo(255);
  return s;
}

std::vector<cv::Mat> clean_training(const cv::Mat& background, int n, cv::RNG& rng) {
  std::vector<cv::Mat> frames;
  for (int i = 0; i < n; ++i) frames.push_back(noisy(background, rng));
  return frames;
}

// Fraction of the pixels in `region` (0/255) whose class is `c`.
double class_fraction(const cv::Mat& classes, const cv::Mat& region, PixelClass c) {
  cv::Mat is_c = classes == static_cast<int>(c);
  return static_cast<double>(cv::countNonZero(is_c & region)) / cv::countNonZero(region);
}

TEST(Horprasert, ObjectIsForegroundAndCastShadowIsShadow) {
  cv::RNG rng(1);
  const Scene s = make_scene(rng);
  HorprasertBackground model;
  model.train(clean_training(s.background, 40, rng), TrainingFrames::background_only);
  const cv::Mat classes = model.classify(s.frame);
  // The shadow is a pure 0.6 × E (α̂ ≈ −0.4/a, CD ≈ noise): all of it is shadow, none foreground.
  EXPECT_GT(class_fraction(classes, s.shadow_truth, PixelClass::shadow), 0.99);
  EXPECT_LT(class_fraction(classes, s.shadow_truth, PixelClass::foreground), 0.005);
  EXPECT_GT(class_fraction(classes, s.object_truth, PixelClass::foreground), 0.999);
  // Silhouette (with clean-up): precision and recall against the known mask. The 0.98 floors
  // allow the clean-up's rounding of the rectangle's corners.
  const MaskScore score = score_mask(model.silhouette(s.frame), s.object_truth);
  EXPECT_GT(score.precision, 0.98) << "recall " << score.recall;
  EXPECT_GT(score.recall, 0.98) << "precision " << score.precision;
}

TEST(Horprasert, DetectionRateHoldsOnFreshBackgroundFrames) {
  cv::RNG rng(2);
  const cv::Mat background = background_scene();
  HorprasertOptions options;
  options.detection_rate = 0.995;
  HorprasertBackground model(options);
  model.train(clean_training(background, 200, rng), TrainingFrames::background_only);
  EXPECT_GT(model.thresholds().cd, 0.0);
  EXPECT_LT(model.thresholds().alpha_lo, 0.0);
  EXPECT_GT(model.thresholds().alpha_hi, 0.0);
  // Fresh frames from the same noise: foreground only through the CD tail, ≈ 1 − r = 0.5 %.
  // Thresholds are fitted in-sample (E, s, b from the same frames), so fresh frames lie a little
  // further out: with 40 frames the rate is ~1.3 %, with 200 (here) ~0.6 %; allow 1.5 × 1 − r.
  double foreground = 0.0;
  for (int i = 0; i < 10; ++i) {
    const cv::Mat classes = model.classify(noisy(background, rng));
    foreground += cv::countNonZero(classes == static_cast<int>(PixelClass::foreground));
  }
  EXPECT_LT(foreground / (10.0 * kWidth * kHeight), 1.5 * (1.0 - options.detection_rate));
  // The learnt E is the scene to within noise / √200 (≈ 0.2 levels), plus 8-bit rounding.
  cv::Mat diff;
  cv::absdiff(model.expected_image(), background, diff);
  double max_diff = 0.0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &max_diff);
  EXPECT_LE(max_diff, 1.0);
}

TEST(Horprasert, HighlightIsNotForeground) {
  cv::RNG rng(3);
  const cv::Mat background = background_scene();
  HorprasertBackground model;
  model.train(clean_training(background, 40, rng), TrainingFrames::background_only);
  cv::Mat brighter;
  background.convertTo(brighter, CV_8UC3, 1.2);  // every palette colour stays below 255
  const cv::Mat classes = model.classify(noisy(brighter, rng));
  cv::Mat all(background.size(), CV_8UC1, cv::Scalar(255));
  EXPECT_GT(class_fraction(classes, all, PixelClass::highlight), 0.99);
}

TEST(Horprasert, TrainsRobustlyOnFramesWithPeople) {
  // Every training frame has the object somewhere (never the same place twice in a row); the
  // median/MAD training must still learn the empty scene.
  cv::RNG rng(4);
  const Scene s = make_scene(rng);
  std::vector<cv::Mat> busy;
  for (int i = 0; i < 41; ++i) {
    cv::Mat clean = s.background.clone();
    clean(cv::Rect((i * 7) % (kWidth - 20), (i * 11) % (kHeight - 30), 20, 30))
        .setTo(cv::Scalar(200, 30, 200));
    busy.push_back(noisy(clean, rng));
  }
  const cv::Mat median = temporal_median(busy);
  cv::Mat diff;
  cv::absdiff(median, s.background, diff);
  double max_diff = 0.0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &max_diff);
  EXPECT_LE(max_diff, 12.0);  // the median of ≥ 35 noise samples is within ~4σ of the truth

  HorprasertBackground model;
  model.train(busy, TrainingFrames::with_foreground);
  const MaskScore score = score_mask(model.silhouette(s.frame), s.object_truth);
  EXPECT_GT(score.precision, 0.95);
  EXPECT_GT(score.recall, 0.95);
  EXPECT_GT(class_fraction(model.classify(s.frame), s.shadow_truth, PixelClass::shadow), 0.95);
}

TEST(Horprasert, BadInputsAreClearErrors) {
  HorprasertBackground model;
  EXPECT_THROW(model.classify(cv::Mat(10, 10, CV_8UC3, cv::Scalar(1, 2, 3))),
               InvalidArgument);  // untrained
  EXPECT_THROW(model.train({}, TrainingFrames::background_only), InvalidArgument);
  EXPECT_THROW(model.train({cv::Mat(10, 10, CV_8UC1)}, TrainingFrames::background_only),
               InvalidArgument);
  EXPECT_THROW(model.train({cv::Mat(10, 10, CV_8UC3), cv::Mat(10, 12, CV_8UC3)},
                           TrainingFrames::background_only),
               DimensionError);
  model.train({cv::Mat(10, 10, CV_8UC3, cv::Scalar(50, 60, 70))}, TrainingFrames::background_only);
  EXPECT_THROW(model.classify(cv::Mat(11, 10, CV_8UC3)), DimensionError);
  HorprasertOptions bad;
  bad.detection_rate = 1.5;
  bad.min_spread = 0;
  try {
    HorprasertBackground b(bad);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("detection_rate"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("min_spread"), std::string::npos);
  }
  EXPECT_THROW(make_background_subtractor("vibe"), InvalidArgument);
}

TEST(Mog2, WrapperFindsTheObjectAndLabelsTheShadow) {
  cv::RNG rng(1);
  const Scene s = make_scene(rng);
  Mog2Options options;
  options.learning_rate = 0.0;  // judge the trained model, not one adapted to the test frame
  Mog2Background model(options);
  model.train(clean_training(s.background, 40, rng), TrainingFrames::background_only);
  const cv::Mat classes = model.classify(s.frame);
  EXPECT_GT(class_fraction(classes, s.object_truth, PixelClass::foreground), 0.99);
  // MOG2's shadow test (brightness ratio in [0.5, 1], small colour change) accepts 0.6 × E.
  EXPECT_GT(class_fraction(classes, s.shadow_truth, PixelClass::shadow), 0.9);
  const MaskScore score = score_mask(model.silhouette(s.frame), s.object_truth);
  EXPECT_GT(score.precision, 0.95);
  EXPECT_GT(score.recall, 0.95);
  EXPECT_EQ(model.name(), "mog2");
}

TEST(Mog2, BadInputsAreClearErrors) {
  Mog2Background model;
  EXPECT_THROW(model.train({}, TrainingFrames::background_only), InvalidArgument);
  EXPECT_THROW(model.train({cv::Mat(10, 10, CV_8UC1)}, TrainingFrames::background_only),
               InvalidArgument);
  Mog2Options bad;
  bad.history = 0;
  EXPECT_THROW(Mog2Background{bad}, InvalidArgument);
}

TEST(ScoreMask, HandComputed) {
  cv::Mat truth = cv::Mat::zeros(10, 10, CV_8UC1), mask = cv::Mat::zeros(10, 10, CV_8UC1);
  truth(cv::Rect(0, 0, 4, 5)).setTo(255);  // 20 pixels
  mask(cv::Rect(2, 0, 4, 5)).setTo(255);   // 20 pixels, 10 shared
  const MaskScore s = score_mask(mask, truth);
  EXPECT_DOUBLE_EQ(s.precision, 0.5);
  EXPECT_DOUBLE_EQ(s.recall, 0.5);
  EXPECT_DOUBLE_EQ(s.iou, 10.0 / 30.0);
}

TEST(BackgroundModelOptions, ProblemsNameEveryBadField) {
  BackgroundModelOptions o;
  EXPECT_TRUE(o.problems().empty());
  o.horprasert.detection_rate = 0.4;
  o.horprasert.outlier_limit = std::numeric_limits<double>::infinity();
  o.cleanup.open_radius_px = -1;
  o.median_frames = 2;
  using ::testing::StartsWith;
  EXPECT_THAT(o.problems(),
              ::testing::ElementsAre(
                  StartsWith("horprasert: detection_rate must be in (0.5, 1), got 0.4"),
                  StartsWith("horprasert: outlier_limit must be finite and > 0, got inf"),
                  StartsWith("cleanup: open_radius_px must be ≥ 0, got -1"),
                  StartsWith("median_frames must be ≥ 3, got 2")));
  // Only the chosen method's options are checked; the frame counts only where they are used.
  o = BackgroundModelOptions{};
  o.method = "mog2";
  o.horprasert.detection_rate = 2.0;
  o.mog2.history = 0;
  o.mog2.learning_rate = 1.5;
  o.background = "empty-scene.avi";
  o.median_frames = 0;
  o.background_frames = 0;
  EXPECT_THAT(o.problems(),
              ::testing::ElementsAre(StartsWith("mog2: history must be ≥ 1, got 0"),
                                     StartsWith("mog2: learning_rate must be −1 or in [0, 1]"),
                                     StartsWith("background_frames must be ≥ 1, got 0")));
  o.method = "vibe";
  EXPECT_THAT(o.problems(), ::testing::Contains("method must be horprasert or mog2, got 'vibe'"));
  try {
    (void)trained_background(o, "footage-never-read.avi");
    FAIL() << "bad options reached the reader";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), StartsWith("background model: method must be horprasert or mog2"));
  }
}

TEST(BackgroundModelOptions, TrainedBackgroundUsesTheOptionsAndTheFootage) {
  // A folder of noisy frames of the scene with the object in a third of them: the robust fit to
  // the footage itself must still find the object in a frame with it.
  cv::RNG rng(3);
  const Scene s = make_scene(rng);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "duet_trained_background_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (int i = 0; i < 30; ++i) {
    const cv::Mat frame = i % 3 == 0 ? s.frame : noisy(s.background, rng);
    ASSERT_TRUE(cv::imwrite((dir / cv::format("f%03d.png", i)).string(), frame));
  }
  BackgroundModelOptions o;
  o.median_frames = 30;
  o.cleanup = MaskCleanup{0, 0};
  o.horprasert.detection_rate = 0.99;
  const auto model = trained_background(o, dir);
  ASSERT_EQ(model->name(), "horprasert");
  EXPECT_EQ(model->cleanup.open_radius_px, 0);
  EXPECT_EQ(dynamic_cast<const HorprasertBackground&>(*model).options().detection_rate, 0.99);
  const MaskScore score = score_mask(model->silhouette(s.frame), s.object_truth);
  EXPECT_GT(score.recall, 0.95);
  EXPECT_GT(score.precision, 0.9);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace duet
