// Vision-stage speed: Horprasert background subtraction beside OpenCV's MOG2 on vtest.avi frames
// (768×576), one thread; camera projection of 1000 points beside cv::projectPoints.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cstdlib>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>

#include "duet/vision/background.hpp"
#include "duet/vision/camera.hpp"
#include "duet/vision/video_io.hpp"

namespace {

std::filesystem::path video_path() {
  const char* env = std::getenv("DUET_DATA");
  return std::filesystem::path(env ? env : DUET_BENCH_DATA_DEFAULT) / "video/vtest.avi";
}

// 100 consecutive frames from the middle of the video, decoded once.
const std::vector<cv::Mat>& frames() {
  static const std::vector<cv::Mat> cached = [] {
    std::vector<cv::Mat> out;
    if (!std::filesystem::exists(video_path())) return out;
    duet::FrameSource source(video_path());
    cv::Mat frame;
    for (int i = 0; i < 400 && source.read(frame); ++i) {
      if (i >= 300) out.push_back(frame.clone());
    }
    return out;
  }();
  return cached;
}

const duet::HorprasertBackground& horprasert() {
  static const duet::HorprasertBackground model = [] {
    duet::HorprasertBackground m;
    m.train(duet::sample_frames(video_path(), 50), duet::TrainingFrames::with_foreground);
    return m;
  }();
  return model;
}

bool have_frames(benchmark::State& state) {
  cv::setNumThreads(1);
  if (frames().empty()) {
    state.SkipWithError(("vtest.avi not found at " + video_path().string()).c_str());
    return false;
  }
  return true;
}

enum class Output { mask, classes, silhouette };

void BM_Horprasert(benchmark::State& state) {
  if (!have_frames(state)) return;
  duet::HorprasertBackground model = horprasert();
  const auto output = static_cast<Output>(state.range(0));
  cv::Mat out;
  std::size_t i = 0;
  for (auto _ : state) {
    const cv::Mat& frame = frames()[i++ % frames().size()];
    if (output == Output::mask) model.foreground_mask(frame, out);
    if (output == Output::classes) model.classify(frame, out);
    if (output == Output::silhouette) model.silhouette(frame, out);
    benchmark::DoNotOptimize(out.data);
  }
  state.SetItemsProcessed(state.iterations());  // items/s = frames/s
  state.SetLabel(output == Output::mask      ? "foreground mask"
                 : output == Output::classes ? "4 classes"
                                             : "mask + open/close");
}
BENCHMARK(BM_Horprasert)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The baseline: MOG2 with OpenCV's defaults (learning each frame, shadow detection on), as
// cv::createBackgroundSubtractorMOG2() is normally used; Arg(1) adds duet's clean-up.
void BM_Mog2(benchmark::State& state) {
  if (!have_frames(state)) return;
  duet::Mog2Background model;
  model.train(std::vector<cv::Mat>(frames().begin(), frames().begin() + 20),
              duet::TrainingFrames::with_foreground);
  cv::Mat out;
  std::size_t i = 0;
  for (auto _ : state) {
    const cv::Mat& frame = frames()[i++ % frames().size()];
    if (state.range(0) == 0)
      model.foreground_mask(frame, out);
    else
      model.silhouette(frame, out);
    benchmark::DoNotOptimize(out.data);
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(state.range(0) == 0 ? "foreground mask" : "mask + open/close");
}
BENCHMARK(BM_Mog2)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

struct ProjectionCase {
  duet::Camera camera;
  Eigen::Matrix3Xd world;
  std::vector<cv::Point3d> world_cv;
  cv::Mat k, dist, rvec, tvec;
};

const ProjectionCase& projection_case() {
  static const ProjectionCase c = [] {
    ProjectionCase p;
    p.camera.width = 768;
    p.camera.height = 576;
    p.camera.K << 1185, 0, 324, 0, 1195, 283, 0, 0, 1;
    p.camera.dist << -0.16, 0.07, 0.001, -0.001, -0.04;
    p.camera.R = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    p.camera.t = Eigen::Vector3d(100, -200, 20000);
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-3000, 3000);
    p.world.resize(3, 1000);
    for (int i = 0; i < 1000; ++i) {
      p.world.col(i) = Eigen::Vector3d(u(rng), u(rng), u(rng));
      p.world_cv.emplace_back(p.world(0, i), p.world(1, i), p.world(2, i));
    }
    p.k = cv::Mat(3, 3, CV_64F);
    cv::Mat r(3, 3, CV_64F);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        p.k.at<double>(i, j) = p.camera.K(i, j);
        r.at<double>(i, j) = p.camera.R(i, j);
      }
    cv::Rodrigues(r, p.rvec);
    p.tvec = (cv::Mat_<double>(3, 1) << p.camera.t[0], p.camera.t[1], p.camera.t[2]);
    p.dist = (cv::Mat_<double>(5, 1) << -0.16, 0.07, 0.001, -0.001, -0.04);
    return p;
  }();
  return c;
}

void BM_CameraProject1000(benchmark::State& state) {
  const ProjectionCase& p = projection_case();
  Eigen::Matrix2Xd pixels(2, 1000);
  for (auto _ : state) {
    p.camera.project(p.world, pixels);
    benchmark::DoNotOptimize(pixels.data());
  }
  state.SetItemsProcessed(1000 * state.iterations());
}
BENCHMARK(BM_CameraProject1000);

void BM_CvProjectPoints1000(benchmark::State& state) {
  cv::setNumThreads(1);
  const ProjectionCase& p = projection_case();
  std::vector<cv::Point2d> pixels;
  for (auto _ : state) {
    cv::projectPoints(p.world_cv, p.rvec, p.tvec, p.k, p.dist, pixels);
    benchmark::DoNotOptimize(pixels.data());
  }
  state.SetItemsProcessed(1000 * state.iterations());
}
BENCHMARK(BM_CvProjectPoints1000);

}  // namespace

BENCHMARK_MAIN();
