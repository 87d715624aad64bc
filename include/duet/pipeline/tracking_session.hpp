// One person tracked through footage, frame in → pose out (thesis §5.3; docs/pipeline.md):
// the silhouette from a background model, the region that follows the person, the start (given,
// or found from the first frames: automatic_start.hpp) and the annealed particle filter. What
// `duet track`, the live loop and the Python module's duet.track run.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <optional>
#include <string>
#include <vector>

#include "duet/model/motion_model.hpp"
#include "duet/render/body_cones.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/track/automatic_start.hpp"
#include "duet/track/body_tracker.hpp"
#include "duet/vision/background.hpp"
#include "duet/vision/camera.hpp"

namespace duet {

/// A known start: where the person stands on the floor (y = 0) at the first frame and which way
/// they face. The pose comes from the first frame's silhouette
/// (BodyTracker::state_from_silhouette).
struct GroundStart {
  double x_mm = 0.0;
  double z_mm = 0.0;
  double heading_rad = 0.0;  ///< about +Y; 0 faces +Z
  /// true: the start's silhouette is looked for only where a person standing at (x, z) can be
  /// (the image of a 1.4 m × 1.4 m × 2.2 m upright box around the spot) and, when the region
  /// follows, the first frame's region is the start pose's outline — for footage with other
  /// people in it. false: the start's silhouette is the first frame's, inside `region`.
  bool near_spot = false;
};

struct TrackingSessionOptions {
  BodyTrackerOptions tracker;
  /// nullopt: the start is found from the first frames (automatic_start); they are held back
  /// until it is found, then tracked in order.
  std::optional<GroundStart> start;
  AutomaticStartOptions automatic_start;
  /// Frame rate of the footage (frames/s): the automatic start's window is in seconds.
  double fps = 30.0;
  /// The silhouette is kept inside this rectangle (px, clipped to the image) until the region
  /// follows the person; empty: the whole image.
  cv::Rect region;
  /// The region follows the person: from the start on, frame t + 1's region is frame t's
  /// estimated outline grown by this share of its size on every side (follow_region; in
  /// [0, 10]). nullopt: the region stays.
  std::optional<double> follow_margin;
  /// The edge map from the frame; false: from the silhouette's boundary (footage whose frames
  /// are silhouettes).
  bool edges_from_frame = true;
  ObservationOptions observation;
  /// Every problem, each starting with its field's name (nested options: "tracker: …").
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument listing every problem.
  void validate() const;
};

/// One tracked frame of a session.
struct SessionFrame {
  long frame = 0;  ///< its index among the frames pushed, from 0
  /// The frame as pushed: the caller's pixels when it was tracked at once (clone it to keep it),
  /// a copy when it was held for the automatic start.
  cv::Mat image;
  cv::Mat mask;          ///< CV_8U, the silhouette the tracker saw (inside `region`)
  cv::Rect region;       ///< where the silhouette was kept; empty: the whole image
  cv::Rect next_region;  ///< where the next frame's is kept (the region after this frame)
  TrackedFrame tracked;
  std::vector<TruncatedCone> cones;  ///< the estimate's cones at its estimated size
  // Wall-clock milliseconds of each step (steady_clock); a start is not counted.
  double silhouette_ms = 0.0;   ///< background subtraction and the region's cut
  double observation_ms = 0.0;  ///< the edge map and the smoothed silhouette (make_observation)
  double search_ms = 0.0;       ///< the annealed search (BodyTracker::track)
  double follow_ms = 0.0;       ///< the estimate's cones and the next region
};

/// Invariants: the options are validated; the tracker starts once, at the first frame (given
/// start) or when the automatic start's window is full (or at finish()); the region moves only
/// from the start on (frames held for the start were all cut with the first region).
class TrackingSession {
 public:
  /// `background` makes the silhouettes (trained); nullptr: the frames are silhouettes (white
  /// on black, > 127 is person). Throws InvalidArgument (bad options, a region outside the
  /// image, and BodyTracker's own).
  TrackingSession(const Camera& camera, MotionModel model,
                  std::unique_ptr<BackgroundSubtractor> background, TrackingSessionOptions options);
  ~TrackingSession();
  TrackingSession(const TrackingSession&) = delete;
  TrackingSession& operator=(const TrackingSession&) = delete;

  /// One frame in (8-bit BGR, or grey for silhouettes; the camera's size); the frames tracked
  /// now out, in order: none while the automatic start waits for its window, then the held
  /// frames at once. Throws NumericalError when a given start finds no silhouette,
  /// DimensionError for a frame of another size.
  std::vector<SessionFrame> push(const cv::Mat& frame);
  /// Starts from the frames still held (footage shorter than the automatic start's window) and
  /// tracks them; nothing when none are.
  std::vector<SessionFrame> finish();

  bool started() const { return started_; }
  long frames_pushed() const { return pushed_; }
  /// How the automatic start was found; nullopt before it, or with a given start.
  const std::optional<AutomaticStart>& automatic_start() const { return found_; }
  /// Where the next frame's silhouette is kept (empty: the whole image).
  const cv::Rect& region() const { return region_; }
  const BodyTracker& tracker() const { return tracker_; }
  const BodyRenderer& renderer() const { return renderer_; }
  const TrackingSessionOptions& options() const { return options_; }

 private:
  cv::Mat silhouette_of(const cv::Mat& frame);
  void start_near_spot(const cv::Mat& frame, const cv::Mat& silhouette);
  BodyState start_given(const TrackingObservation& first);
  void start_and_track_held(std::vector<SessionFrame>& out);
  SessionFrame track(SessionFrame frame, const TrackingObservation& observation, bool move_region);

  TrackingSessionOptions options_;
  BodyTracker tracker_;
  BodyRenderer renderer_;
  std::unique_ptr<BackgroundSubtractor> background_;
  std::size_t start_window_ = 1;
  std::vector<SessionFrame> held_frames_;
  std::vector<TrackingObservation> held_observations_;
  std::optional<AutomaticStart> found_;
  cv::Rect region_;
  cv::Mat grey_;
  bool started_ = false;
  long pushed_ = 0;
};

}  // namespace duet
