#include "duet/pipeline/live_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>

#include "duet/io/error.hpp"

namespace duet {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

LiveLoopOptions validated(LiveLoopOptions options) {
  options.validate();
  return options;
}

}  // namespace

TrackingSessionOptions live_tracking_options() {
  TrackingSessionOptions options;
  options.follow_margin = 0.35;
  return options;
}

std::vector<std::string> LiveLoopOptions::problems() const {
  std::vector<std::string> out;
  for (const std::string& p : tracking.problems()) out.push_back("tracking: " + p);
  for (const std::string& p : response.problems()) out.push_back("response: " + p);
  for (const std::string& p : compositor.problems()) out.push_back("compositor: " + p);
  if (!scene_from_model.rotation.allFinite() || !scene_from_model.translation_mm.allFinite())
    out.emplace_back("scene_from_model must be finite");
  return out;
}

void LiveLoopOptions::validate() const { throw_problems("live loop", problems()); }

LiveLoop::LiveLoop(const Camera& camera, MotionModel track_model,
                   std::unique_ptr<BackgroundSubtractor> background, const DualHmm& dual,
                   LiveLoopOptions options)
    : options_(validated(std::move(options))),
      dual_(dual),
      session_(camera, std::move(track_model), std::move(background), options_.tracking),
      compositor_(camera, options_.compositor),
      stream_(dual_, options_.response),
      model_from_scene_(options_.scene_from_model.inverse()) {
  const auto& tracker_points = session_.tracker().model().points;
  for (const auto& name : dual_.parts().point_names_a) {
    const auto it = std::find(tracker_points.begin(), tracker_points.end(), name);
    if (it == tracker_points.end())
      throw InvalidArgument(fmt::format(
          "live loop: the tracking model has no point '{}', which the response model's A needs",
          name));
    a_columns_.push_back(static_cast<Eigen::Index>(it - tracker_points.begin()));
  }
  const auto& b_names = dual_.parts().point_names_b;
  const auto mapping = find_vertex_mapping(b_names);
  if (!mapping)
    throw InvalidArgument("live loop: no built-in body mapping fits the response model's B points");
  b_mapping_ = *mapping;
  b_frame_.point_names = b_names;
  b_frame_.fps = dual_.parts().fps;
  b_frame_.positions_mm.resize(1, static_cast<Eigen::Index>(3 * b_names.size()));
}

std::vector<GeneratedFrame> LiveLoop::respond(std::vector<SessionFrame> tracked) {
  std::vector<GeneratedFrame> generated;
  for (SessionFrame& s : tracked) {
    Pending p;
    p.out.frame = s.frame;
    p.out.roi = s.region.area() > 0 ? s.region : cv::Rect(0, 0, s.image.cols, s.image.rows);
    p.out.a_vertices = s.tracked.vertices_mm;
    p.out.a_pose_mm = s.tracked.pose_mm;
    p.out.times.silhouette_ms = s.silhouette_ms;
    p.out.times.track_ms = s.observation_ms + s.search_ms + s.follow_ms;
    p.frame = s.image.clone();
    p.mask = std::move(s.mask);
    p.a_cones = std::move(s.cones);

    const auto start = Clock::now();
    Eigen::VectorXd a_scene(3 * static_cast<Eigen::Index>(a_columns_.size()));
    for (std::size_t i = 0; i < a_columns_.size(); ++i)
      a_scene.segment<3>(3 * static_cast<Eigen::Index>(i)) =
          s.tracked.pose_mm.segment<3>(3 * a_columns_[i]);
    for (GeneratedFrame& g : stream_.push(transformed_pose(a_scene, model_from_scene_)))
      generated.push_back(std::move(g));
    p.out.times.respond_ms = ms_since(start);
    pending_.push_back(std::move(p));
  }
  return generated;
}

std::vector<LiveFrame> LiveLoop::push(const cv::Mat& frame) {
  std::vector<LiveFrame> out;
  deliver(respond(session_.push(frame)), out);
  return out;
}

std::vector<LiveFrame> LiveLoop::finish() {
  std::vector<LiveFrame> out;
  deliver(respond(session_.finish()), out);
  const auto start = Clock::now();
  const std::vector<GeneratedFrame> generated = stream_.finish();
  const double respond_ms = ms_since(start);
  if (!pending_.empty()) pending_.front().out.times.respond_ms += respond_ms;
  deliver(generated, out);
  return out;
}

void LiveLoop::deliver(const std::vector<GeneratedFrame>& generated, std::vector<LiveFrame>& out) {
  std::vector<TruncatedCone> b_cones;
  for (const GeneratedFrame& g : generated) {
    if (pending_.empty() || pending_.front().out.frame != static_cast<long>(g.frame))
      throw NumericalError(
          fmt::format("live loop: the response stream decided frame {} out of order", g.frame));
    Pending p = std::move(pending_.front());
    pending_.pop_front();
    const auto start = Clock::now();
    p.out.b_pose_mm = transformed_pose(g.pose_mm, options_.scene_from_model);
    p.out.latency_frames = g.latency_frames;
    b_frame_.positions_mm.row(0) = p.out.b_pose_mm.transpose();
    const MotionClip b_vertices = body_vertices(b_frame_, b_mapping_);
    body_cones(body_vertex_matrix(b_vertices, 0), options_.b_size, b_cones);
    compositor_.composite(p.frame, b_cones, p.a_cones, p.mask, layers_);
    p.out.composite = layers_.image.clone();
    p.out.times.composite_ms = ms_since(start);
    out.push_back(std::move(p.out));
  }
}

}  // namespace duet
