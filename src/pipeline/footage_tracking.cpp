#include "duet/pipeline/footage_tracking.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "duet/body/body_model.hpp"
#include "duet/io/error.hpp"
#include "duet/vision/background.hpp"
#include "duet/vision/video_io.hpp"

namespace duet {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

InvalidArgument past_the_end(const FootageTrackingOptions& o, long frames) {
  return InvalidArgument(fmt::format("track: start_frame {} is past the end of {} ({} frames)",
                                     o.start_frame, o.footage.string(), frames));
}

}  // namespace

std::vector<std::string> FootageTrackingOptions::problems() const {
  std::vector<std::string> out;
  if (footage.empty()) out.emplace_back("footage must name a video or a folder of frames");
  if (!silhouettes)
    for (const std::string& p : background_model.problems())
      out.push_back("background_model: " + p);
  if (!(fps > 0.0) || !std::isfinite(fps))
    out.push_back(fmt::format("fps must be positive, got {}", fps));
  if (start_frame < 0) out.push_back(fmt::format("start_frame must be ≥ 0, got {}", start_frame));
  if (max_frames < 0) out.push_back(fmt::format("max_frames must be ≥ 0, got {}", max_frames));
  // The session's rate is the footage's, set when it is opened.
  TrackingSessionOptions s = session;
  s.fps = 30.0;
  for (const std::string& p : s.problems()) out.push_back("session: " + p);
  return out;
}

void FootageTrackingOptions::validate() const { throw_problems("track", problems()); }

FootageTrack track_footage(const Camera& camera, MotionModel model,
                           const FootageTrackingOptions& options,
                           const TrackedFrameCallback& on_frame) {
  options.validate();
  const std::string input = options.footage.string();
  FrameSource source(options.footage);  // fails early, before training, on an unreadable input
  source.folder_fps = options.fps;
  FootageTrack out;
  out.fps = options.fps_overrides_video || source.fps() <= 0.0 ? options.fps : source.fps();
  if (source.size() != cv::Size(camera.width, camera.height)) {
    throw DimensionError(fmt::format("frames of {} against the camera's {}×{} (width)", input,
                                     camera.width, camera.height),
                         camera.width, source.size().width);
  }

  std::unique_ptr<BackgroundSubtractor> background;
  if (!options.silhouettes)
    background = trained_background(options.background_model, options.footage);
  TrackingSessionOptions session_options = options.session;
  session_options.fps = out.fps;
  if (options.silhouettes) session_options.edges_from_frame = false;
  TrackingSession session(camera, std::move(model), std::move(background), session_options);

  cv::Mat frame;
  for (long skipped = 0; skipped < options.start_frame; ++skipped)
    if (!source.read(frame)) throw past_the_end(options, skipped);

  const long available =
      source.frame_count() < 0 ? -1 : std::max<long>(0, source.frame_count() - options.start_frame);
  FootageProgress progress;
  progress.fps = out.fps;
  progress.frames_expected =
      options.max_frames > 0 && (available < 0 || options.max_frames < available)
          ? options.max_frames
          : available;
  std::vector<Eigen::VectorXd> poses;
  std::vector<BodyVertexMatrix> vertices;
  const auto keep = [&](const std::vector<SessionFrame>& tracked) {
    for (const SessionFrame& f : tracked) {
      out.tracking_seconds += f.search_ms / 1000.0;
      out.evaluations += f.tracked.report.evaluations;
      poses.push_back(f.tracked.pose_mm);
      vertices.push_back(f.tracked.vertices_mm);
      progress.frames_done = static_cast<long>(poses.size());
      if (on_frame) on_frame(f, progress);
    }
  };
  const auto loop_start = Clock::now();
  while ((options.max_frames == 0 || session.frames_pushed() < options.max_frames) &&
         source.read(frame))
    keep(session.push(frame));
  keep(session.finish());
  out.loop_seconds = seconds_since(loop_start);
  if (poses.empty() && options.start_frame > 0) throw past_the_end(options, options.start_frame);
  if (poses.empty()) throw InvalidArgument(fmt::format("track: {} holds no frames", input));
  out.automatic_start = session.automatic_start();

  for (const auto& name : body_vertex_names()) out.vertices.point_names.emplace_back(name);
  out.vertices.fps = out.fps;
  out.vertices.positions_mm.resize(static_cast<Eigen::Index>(poses.size()), 3 * kBodyVertexCount);
  out.points.point_names = session.tracker().model().points;
  out.points.fps = out.fps;
  out.points.positions_mm.resize(static_cast<Eigen::Index>(poses.size()), poses.front().size());
  for (std::size_t f = 0; f < poses.size(); ++f) {
    const auto row = static_cast<Eigen::Index>(f);
    out.vertices.positions_mm.row(row) =
        Eigen::Map<const Eigen::RowVectorXd>(vertices[f].data(), 3 * kBodyVertexCount);
    out.points.positions_mm.row(row) = poses[f].transpose();
  }
  return out;
}

}  // namespace duet
