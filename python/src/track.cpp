// duet.track: one person's 3D pose from single-camera footage (the annealed particle filter
// with the motion model as its prior), as `duet track` runs it: one track_footage call.
#include <fmt/format.h>

#include <numbers>

#include "duet/pipeline/footage_tracking.hpp"
#include "duet/vision/camera.hpp"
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
  FootageTrackingOptions options;
  options.footage = path_string(video_arg);
  options.silhouettes = silhouettes;
  options.background_model.method = method;
  options.background_model.median_frames = median_frames;
  options.max_frames = max_frames;
  options.fps = fps;
  options.session.tracker.annealing.layers = layers;
  options.session.tracker.annealing.particles = particles;
  options.session.tracker.annealing.threads = threads;
  options.session.tracker.annealing.seed = seed;
  if (init)
    options.session.start = GroundStart{std::get<0>(*init), std::get<1>(*init),
                                        std::get<2>(*init) * std::numbers::pi / 180.0, false};
  if (const std::vector<std::string> problems = options.problems(); !problems.empty())
    throw py::value_error(fmt::format("{}", fmt::join(problems, "; ")));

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

  const bool has_progress = !progress.is_none();
  FootageTrack tracked;
  {
    py::gil_scoped_release release;
    tracked = track_footage(camera, std::move(model), options,
                            [&](const SessionFrame&, const FootageProgress& p) {
                              py::gil_scoped_acquire gil;
                              if (PyErr_CheckSignals() != 0) throw py::error_already_set();
                              if (has_progress) progress(p.frames_done, p.frames_expected);
                            });
  }
  Clip point_clip;
  point_clip.clip = std::move(tracked.points);
  if (!vertices) return py::cast(std::move(point_clip));
  Clip vertex_clip;
  vertex_clip.clip = std::move(tracked.vertices);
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
    median_frames (≥ 3) frames of the footage itself.
max_frames: stop after this many (0: all). layers, particles: the annealed particle filter's
    M x N; threads (0: all cores; results do not change), seed.
init: (x_mm, z_mm, heading_deg) ground position and heading of the first frame (None: found
    from the first frames as duet track finds it: the foot point on the floor, the heading from
    the direction of motion). fps: frame rate of a folder of images.
progress: None or progress(frames_done, total_frames) after each frame (total -1 if unknown).
Returns a duet.Clip of the model's points (mm, world frame, the footage's fps) — what duet track
writes as <out>.points.csv — or, with vertices=True, (that clip, the 20 body vertices' clip).
The GIL is released while tracking; Ctrl-C raises KeyboardInterrupt after the current frame.)doc");
}

}  // namespace duet::python
