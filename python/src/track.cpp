// duet.track: one person's 3D pose from single-camera footage (the annealed particle filter
// with the motion model as its prior), as `duet track` runs it.
#include <fmt/format.h>

#include <numbers>
#include <opencv2/imgproc.hpp>

#include "duet/io/body_model.hpp"
#include "duet/io/error.hpp"
#include "duet/track/body_tracker.hpp"
#include "duet/vision/background.hpp"
#include "duet/vision/camera.hpp"
#include "duet/vision/video_io.hpp"
#include "models.hpp"

namespace duet::python {
namespace {

namespace fs = std::filesystem;

std::string path_string(const py::object& path) {
  return py::module_::import("os").attr("fspath")(path).cast<std::string>();
}

py::object track(const py::object& video_arg, const py::object& camera_arg,
                 const py::object& model_arg, bool silhouettes, const std::string& method,
                 int median_frames, long max_frames, int layers, int particles, int threads,
                 std::uint64_t seed, std::optional<std::tuple<double, double, double>> init,
                 double fps, bool vertices, py::object progress) {
  std::vector<std::string> problems;
  if (method != "horprasert" && method != "mog2")
    problems.push_back(fmt::format("method: 'horprasert' or 'mog2', got '{}'", method));
  if (median_frames < 1)
    problems.push_back(fmt::format("median_frames: must be ≥ 1, got {}", median_frames));
  if (max_frames < 0)
    problems.push_back(fmt::format("max_frames: must be ≥ 0, got {}", max_frames));
  if (!(fps > 0.0)) problems.push_back(fmt::format("fps: must be > 0, got {}", fps));
  if (!problems.empty()) throw py::value_error(fmt::format("{}", fmt::join(problems, "; ")));

  const std::string input = path_string(video_arg);
  const std::string camera_path = path_string(camera_arg);
  const Camera camera = fs::path(camera_path).extension() == ".xml"
                            ? import_tsai_camera(camera_path)
                            : read_camera(camera_path);
  validate(camera, fmt::format("camera {}", camera_path));
  MotionModel model;
  if (py::isinstance<PyGaussianHmm>(model_arg)) {
    model = model_arg.cast<const PyGaussianHmm&>().model;
  } else {
    model = load_motion_model(path_string(model_arg));
  }
  BodyTrackerOptions options;
  options.annealing.layers = layers;
  options.annealing.particles = particles;
  options.annealing.threads = threads;
  options.annealing.seed = seed;
  options.validate();

  const bool has_progress = !progress.is_none();
  std::vector<Eigen::VectorXd> poses;
  std::vector<BodyVertexMatrix> vertex_frames;
  std::vector<std::string> points;
  double rate = fps;
  {
    py::gil_scoped_release release;
    FrameSource source(input);
    source.folder_fps = fps;
    if (source.size() != cv::Size(camera.width, camera.height)) {
      throw DimensionError(fmt::format("frames of {} against the camera's {}×{} (width)", input,
                                       camera.width, camera.height),
                           camera.width, source.size().width);
    }
    BodyTracker tracker(camera, std::move(model), options);
    std::unique_ptr<BackgroundSubtractor> background;
    if (!silhouettes) {
      if (method == "horprasert") {
        background = std::make_unique<HorprasertBackground>();
      } else {
        background = std::make_unique<Mog2Background>();
      }
      background->train(sample_frames(input, median_frames), TrainingFrames::with_foreground);
    }
    const long total =
        max_frames > 0 && (source.frame_count() < 0 || max_frames < source.frame_count())
            ? max_frames
            : source.frame_count();
    cv::Mat frame, mask, grey;
    while ((max_frames == 0 || static_cast<long>(poses.size()) < max_frames) &&
           source.read(frame)) {
      if (background) {
        background->silhouette(frame, mask);
      } else {
        cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
        cv::threshold(grey, mask, 127, 255, cv::THRESH_BINARY);
      }
      const TrackingObservation observation =
          make_observation(silhouettes ? cv::Mat() : frame, mask);
      if (poses.empty()) {
        BodyState start = tracker.state_from_silhouette(observation);
        if (init) {
          start.x_mm = std::get<0>(*init);
          start.z_mm = std::get<1>(*init);
          start.heading_rad = std::get<2>(*init) * std::numbers::pi / 180.0;
        }
        tracker.initialise(start);
      }
      const TrackedFrame tracked = tracker.track(observation);
      poses.push_back(tracked.pose_mm);
      vertex_frames.push_back(tracked.vertices_mm);
      {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        if (has_progress) progress(static_cast<long>(poses.size()), total);
      }
    }
    if (poses.empty()) throw InvalidArgument(fmt::format("track: {} holds no frames", input));
    if (source.fps() > 0.0) rate = source.fps();
    points = tracker.model().points;
  }

  Clip point_clip;
  point_clip.clip.point_names = points;
  point_clip.clip.fps = rate;
  point_clip.clip.positions_mm.resize(static_cast<Eigen::Index>(poses.size()),
                                      poses.front().size());
  Clip vertex_clip;
  for (const auto& name : body_vertex_names()) vertex_clip.clip.point_names.emplace_back(name);
  vertex_clip.clip.fps = rate;
  vertex_clip.clip.positions_mm.resize(static_cast<Eigen::Index>(poses.size()),
                                       3 * kBodyVertexCount);
  for (std::size_t f = 0; f < poses.size(); ++f) {
    const auto row = static_cast<Eigen::Index>(f);
    point_clip.clip.positions_mm.row(row) = poses[f].transpose();
    vertex_clip.clip.positions_mm.row(row) =
        Eigen::Map<const Eigen::RowVectorXd>(vertex_frames[f].data(), 3 * kBodyVertexCount);
  }
  if (!vertices) return py::cast(std::move(point_clip));
  return py::make_tuple(std::move(point_clip), std::move(vertex_clip));
}

}  // namespace

void bind_track(py::module_& m) {
  m.def("track", &track, py::arg("video"), py::arg("camera"), py::arg("model"), py::kw_only(),
        py::arg("silhouettes") = false, py::arg("method") = "horprasert",
        py::arg("median_frames") = 50, py::arg("max_frames") = 0, py::arg("layers") = 10,
        py::arg("particles") = 256, py::arg("threads") = 0, py::arg("seed") = 1,
        py::arg("init") = py::none(), py::arg("fps") = 30.0, py::arg("vertices") = false,
        py::arg("progress") = py::none(),
        R"doc(Tracks one person's 3D pose in single-camera footage, as duet track does.

video: a video file or a folder of frames in name order; with silhouettes=True a folder of
    silhouettes (white on black) instead, used as they are.
camera: the camera file (JSON, duet calibrate) or a Tsai calibration (.xml).
model: a duet.GaussianHmm in the body frame (GaussianHmm.fit(..., frame="body")) or its file.
method: background subtraction, "horprasert" or "mog2", trained on a temporal median of
    median_frames frames of the footage itself.
max_frames: stop after this many (0: all). layers, particles: the annealed particle filter's
    M x N; threads (0: all cores; results do not change), seed.
init: (x_mm, z_mm, heading_deg) ground position and heading of the first frame (None: from the
    first silhouette). fps: frame rate of a folder of images.
progress: None or progress(frames_done, total_frames) after each frame (total -1 if unknown).
Returns a duet.Clip of the model's points (mm, world frame, the footage's fps) — what duet track
writes as <out>.points.csv — or, with vertices=True, (that clip, the 20 body vertices' clip).
The GIL is released while tracking; Ctrl-C raises KeyboardInterrupt after the current frame.)doc");
}

}  // namespace duet::python
