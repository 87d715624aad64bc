#include "live_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <opencv2/imgproc.hpp>

#include "duet/io/error.hpp"
#include "duet/track/follow_region.hpp"

namespace duet::cli {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

LiveLoop::LiveLoop(LiveLoopParts parts)
    : parts_(std::move(parts)),
      compositor_(parts_.camera, parts_.compositor),
      stream_(*parts_.dual, parts_.response),
      model_from_scene_(parts_.scene_from_model.inverse()) {
  if (parts_.tracker == nullptr || parts_.background == nullptr)
    throw InvalidArgument("live loop: a tracker and a background model are needed");
  const auto& tracker_points = parts_.tracker->model().points;
  for (const auto& name : parts_.dual->parts().point_names_a) {
    const auto it = std::find(tracker_points.begin(), tracker_points.end(), name);
    if (it == tracker_points.end())
      throw InvalidArgument(fmt::format(
          "live loop: the tracking model has no point '{}', which the response model's A needs",
          name));
    a_columns_.push_back(static_cast<Eigen::Index>(it - tracker_points.begin()));
  }
  const auto& b_names = parts_.dual->parts().point_names_b;
  const auto mapping = find_vertex_mapping(b_names);
  if (!mapping)
    throw InvalidArgument("live loop: no built-in body mapping fits the response model's B points");
  b_mapping_ = *mapping;
  b_frame_.point_names = b_names;
  b_frame_.fps = parts_.dual->parts().fps;
  b_frame_.positions_mm.resize(1, static_cast<Eigen::Index>(3 * b_names.size()));
}

cv::Rect LiveLoop::roi_around(const std::vector<TruncatedCone>& cones) const {
  return follow_region(compositor_.renderer(), cones, parts_.roi_margin);
}

void LiveLoop::initialise(const cv::Mat& first_frame, double x_mm, double z_mm,
                          double heading_rad) {
  // Where a person standing at (x, z) can be: a 2.2 m × 1.4 m upright box around the spot.
  std::vector<cv::Point> corners;
  for (const double dx : {-700.0, 700.0})
    for (const double dz : {-700.0, 700.0})
      for (const double y : {0.0, 2200.0}) {
        const Eigen::Vector2d p = parts_.camera.project(Eigen::Vector3d(x_mm + dx, y, z_mm + dz));
        if (p.allFinite()) corners.emplace_back(static_cast<int>(p.x()), static_cast<int>(p.y()));
      }
  const cv::Rect image(0, 0, parts_.camera.width, parts_.camera.height);
  const cv::Rect box = corners.empty() ? image : (cv::boundingRect(corners) & image);
  cv::Mat full;
  parts_.background->silhouette(first_frame, full);
  const cv::Mat mask = keep_region(full, box);
  BodyState start = parts_.tracker->state_from_silhouette(make_observation(first_frame, mask));
  start.x_mm = x_mm;
  start.z_mm = z_mm;
  start.heading_rad = heading_rad;
  parts_.tracker->initialise(start);
  next_roi_ = roi_around(body_cones(parts_.tracker->world_vertices(start), parts_.a_size));
}

std::vector<LiveFrame> LiveLoop::push(const cv::Mat& frame) {
  Pending p;
  p.out.frame = pushed_++;
  p.frame = frame.clone();

  auto start = Clock::now();
  cv::Mat full;
  parts_.background->silhouette(frame, full);
  p.out.roi = next_roi_.area() > 0 ? next_roi_ : cv::Rect(0, 0, frame.cols, frame.rows);
  p.mask = keep_region(full, p.out.roi);
  p.out.times.silhouette_ms = ms_since(start);

  start = Clock::now();
  const TrackedFrame tracked = parts_.tracker->track(make_observation(frame, p.mask));
  p.out.a_vertices = tracked.vertices_mm;
  p.out.a_pose_mm = tracked.pose_mm;
  // The person's cones at the size the tracker estimates (for the occlusion and the region).
  BodySize scaled;
  body_cones(tracked.vertices_mm, parts_.tracker->scaled_body_size(tracked.state.scale, scaled),
             p.a_cones);
  next_roi_ = roi_around(p.a_cones);
  p.out.times.track_ms = ms_since(start);

  start = Clock::now();
  Eigen::VectorXd a_scene(3 * static_cast<Eigen::Index>(a_columns_.size()));
  for (std::size_t i = 0; i < a_columns_.size(); ++i)
    a_scene.segment<3>(3 * static_cast<Eigen::Index>(i)) =
        tracked.pose_mm.segment<3>(3 * a_columns_[i]);
  const std::vector<GeneratedFrame> generated =
      stream_.push(transformed_pose(a_scene, model_from_scene_));
  p.out.times.respond_ms = ms_since(start);
  pending_.push_back(std::move(p));

  std::vector<LiveFrame> out;
  deliver(generated, out);
  return out;
}

std::vector<LiveFrame> LiveLoop::finish() {
  std::vector<LiveFrame> out;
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
    p.out.b_pose_mm = transformed_pose(g.pose_mm, parts_.scene_from_model);
    p.out.latency_frames = g.latency_frames;
    b_frame_.positions_mm.row(0) = p.out.b_pose_mm.transpose();
    const MotionClip b_vertices = body_vertices(b_frame_, b_mapping_);
    body_cones(body_vertex_matrix(b_vertices, 0), parts_.b_size, b_cones);
    compositor_.composite(p.frame, b_cones, p.a_cones, p.mask, layers_);
    p.out.composite = layers_.image.clone();
    p.out.times.composite_ms = ms_since(start);
    out.push_back(std::move(p.out));
  }
}

}  // namespace duet::cli
