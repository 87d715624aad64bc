#include "duet/pipeline/tracking_session.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "duet/io/error.hpp"
#include "duet/track/follow_region.hpp"

namespace duet {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// A nested options struct's problems, under its field's name.
void nested_problems(const char* field, const std::vector<std::string>& problems,
                     std::vector<std::string>& out) {
  for (const std::string& p : problems) out.push_back(fmt::format("{}: {}", field, p));
}

TrackingSessionOptions validated(TrackingSessionOptions options) {
  options.validate();
  return options;
}

}  // namespace

std::vector<std::string> TrackingSessionOptions::problems() const {
  std::vector<std::string> out;
  nested_problems("tracker", tracker.problems(), out);
  if (!start) nested_problems("automatic_start", automatic_start.problems(), out);
  if (start && !(std::isfinite(start->x_mm) && std::isfinite(start->z_mm) &&
                 std::isfinite(start->heading_rad)))
    out.push_back(fmt::format("start must be finite, got x {} mm, z {} mm, heading {} rad",
                              start->x_mm, start->z_mm, start->heading_rad));
  if (!(fps > 0.0) || !std::isfinite(fps))
    out.push_back(fmt::format("fps must be positive, got {}", fps));
  if (region.width < 0 || region.height < 0)
    out.push_back(fmt::format("region must not have a negative size, got {}×{}", region.width,
                              region.height));
  if (follow_margin && !(*follow_margin >= 0.0 && *follow_margin <= 10.0))
    out.push_back(fmt::format("follow_margin must be in [0, 10], got {}", *follow_margin));
  nested_problems("observation", observation.problems(), out);
  return out;
}

void TrackingSessionOptions::validate() const { throw_problems("tracking session", problems()); }

TrackingSession::TrackingSession(const Camera& camera, MotionModel model,
                                 std::unique_ptr<BackgroundSubtractor> background,
                                 TrackingSessionOptions options)
    : options_(validated(std::move(options))),
      tracker_(camera, std::move(model), options_.tracker),
      renderer_(camera),
      background_(std::move(background)) {
  const cv::Rect image(0, 0, camera.width, camera.height);
  region_ = options_.region & image;
  if (options_.region.area() > 0 && region_.area() == 0)
    throw InvalidArgument(
        fmt::format("tracking session: the region {},{} {}×{} lies outside the {}×{} image",
                    options_.region.x, options_.region.y, options_.region.width,
                    options_.region.height, camera.width, camera.height));
  if (!options_.start)
    start_window_ = static_cast<std::size_t>(
                        std::ceil(options_.automatic_start.window_s * options_.fps - 1e-9)) +
                    1;
}

TrackingSession::~TrackingSession() = default;

cv::Mat TrackingSession::silhouette_of(const cv::Mat& frame) {
  const Camera& camera = tracker_.camera();
  if (frame.cols != camera.width || frame.rows != camera.height)
    throw DimensionError(fmt::format("tracking session: a {}×{} frame against the camera's {}×{} "
                                     "(width)",
                                     frame.cols, frame.rows, camera.width, camera.height),
                         camera.width, frame.cols);
  cv::Mat silhouette;
  if (background_ != nullptr) {
    background_->silhouette(frame, silhouette);
  } else {
    if (frame.channels() == 1) {
      grey_ = frame;
    } else {
      cv::cvtColor(frame, grey_, cv::COLOR_BGR2GRAY);
    }
    cv::threshold(grey_, silhouette, 127, 255, cv::THRESH_BINARY);
  }
  return silhouette;
}

void TrackingSession::start_near_spot(const cv::Mat& frame, const cv::Mat& silhouette) {
  const GroundStart& given = *options_.start;
  const Camera& camera = tracker_.camera();
  // Where a person standing at (x, z) can be: a 2.2 m × 1.4 m upright box around the spot.
  std::vector<cv::Point> corners;
  for (const double dx : {-700.0, 700.0})
    for (const double dz : {-700.0, 700.0})
      for (const double y : {0.0, 2200.0}) {
        const Eigen::Vector2d p =
            camera.project(Eigen::Vector3d(given.x_mm + dx, y, given.z_mm + dz));
        if (p.allFinite()) corners.emplace_back(static_cast<int>(p.x()), static_cast<int>(p.y()));
      }
  const cv::Rect image(0, 0, camera.width, camera.height);
  const cv::Rect box = corners.empty() ? image : (cv::boundingRect(corners) & image);
  const BodyState start =
      start_given(make_observation(options_.edges_from_frame ? frame : cv::Mat(),
                                   keep_region(silhouette, box), options_.observation));
  if (options_.follow_margin) {
    BodySize scaled;
    region_ = follow_region(
        renderer_,
        body_cones(tracker_.world_vertices(start), tracker_.scaled_body_size(start.scale, scaled)),
        *options_.follow_margin);
  }
}

BodyState TrackingSession::start_given(const TrackingObservation& first) {
  const GroundStart& given = *options_.start;
  BodyState start = tracker_.state_from_silhouette(first);
  start.x_mm = given.x_mm;
  start.z_mm = given.z_mm;
  start.heading_rad = given.heading_rad;
  tracker_.initialise(start);
  started_ = true;
  return start;
}

std::vector<SessionFrame> TrackingSession::push(const cv::Mat& frame) {
  std::vector<SessionFrame> out;
  SessionFrame f;
  f.frame = pushed_++;
  auto start = Clock::now();
  const cv::Mat silhouette = silhouette_of(frame);
  f.silhouette_ms = ms_since(start);
  if (!started_ && options_.start && options_.start->near_spot) start_near_spot(frame, silhouette);
  start = Clock::now();
  f.region = region_;
  f.mask = region_.area() > 0 ? keep_region(silhouette, region_) : silhouette;
  f.silhouette_ms += ms_since(start);
  start = Clock::now();
  ObservationOptions observation_options = options_.observation;
  observation_options.region = f.region;  // a foot cut off by the region is not the foot
  TrackingObservation observation =
      make_observation(options_.edges_from_frame ? frame : cv::Mat(), f.mask, observation_options);
  f.observation_ms = ms_since(start);
  if (!started_ && options_.start) start_given(observation);
  if (started_) {
    f.image = frame;
    out.push_back(track(std::move(f), observation, true));
    return out;
  }
  f.image = frame.clone();
  held_frames_.push_back(std::move(f));
  held_observations_.push_back(std::move(observation));
  if (held_frames_.size() >= start_window_) start_and_track_held(out);
  return out;
}

std::vector<SessionFrame> TrackingSession::finish() {
  std::vector<SessionFrame> out;
  if (!started_ && !held_frames_.empty()) start_and_track_held(out);
  return out;
}

void TrackingSession::start_and_track_held(std::vector<SessionFrame>& out) {
  found_ =
      duet::automatic_start(tracker_, held_observations_, options_.fps, options_.automatic_start);
  tracker_.initialise(found_->state);
  started_ = true;
  // The region moves only from the last held frame on: the held frames were cut with the first
  // region.
  for (std::size_t i = 0; i < held_frames_.size(); ++i)
    out.push_back(
        track(std::move(held_frames_[i]), held_observations_[i], i + 1 == held_frames_.size()));
  held_frames_.clear();
  held_observations_.clear();
}

SessionFrame TrackingSession::track(SessionFrame f, const TrackingObservation& observation,
                                    bool move_region) {
  auto start = Clock::now();
  f.tracked = tracker_.track(observation);
  f.search_ms = ms_since(start);
  start = Clock::now();
  BodySize scaled;
  body_cones(f.tracked.vertices_mm, tracker_.scaled_body_size(f.tracked.state.scale, scaled),
             f.cones);
  if (options_.follow_margin && move_region)
    region_ = follow_region(renderer_, f.cones, *options_.follow_margin);
  f.next_region = region_;
  f.follow_ms = ms_since(start);
  return f;
}

}  // namespace duet
