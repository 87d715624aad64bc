// The live loop (docs/pipeline.md): for every video frame, in order, the tracked pose of the real
// person A (a TrackingSession: silhouette, the region that follows A, the annealed particle
// filter), B's answer from the streaming response decoder, and B composited into the frame — each
// stage timed against the 33 ms budget of 30 frames/s. B's frame f is decided some frames after A's
// frame f arrived (the windowed decoder's look-ahead), so the loop holds the frames in between
// and hands each composite out as soon as its B frame exists.
#pragma once
#include <Eigen/Core>
#include <deque>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "duet/body/body_model.hpp"
#include "duet/decode/response.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/model/dual_hmm.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/pipeline/tracking_session.hpp"
#include "duet/render/compositor.hpp"
#include "duet/vision/background.hpp"
#include "duet/vision/camera.hpp"

namespace duet {

/// Milliseconds one frame spent in each stage (wall clock, steady_clock).
struct LiveStageTimes {
  double silhouette_ms = 0.0;  ///< background subtraction and the region's cut
  double track_ms = 0.0;       ///< A's observation, the annealed search, A's cones, the next region
  double respond_ms = 0.0;
  double composite_ms = 0.0;
  double total_ms() const { return silhouette_ms + track_ms + respond_ms + composite_ms; }
};

/// One finished frame. Poses are in the scene (camera world) frame, mm.
struct LiveFrame {
  long frame = 0;
  cv::Mat composite;                ///< CV_8UC3, the camera's size
  BodyVertexMatrix a_vertices;      ///< the tracked person A
  Eigen::VectorXd a_pose_mm;        ///< A's tracked points (the tracker model's points)
  Eigen::VectorXd b_pose_mm;        ///< B's generated points (the dual model's B points)
  Eigen::Index latency_frames = 0;  ///< input frames after this one that B's decision waited for
  cv::Rect roi;                     ///< where the silhouette was looked for
  LiveStageTimes times;
};

/// The live loop's tracking defaults: the region follows A (margin 0.35 of A's outline, at
/// least 12 px, on every side), so the silhouette outside it (other pedestrians) is dropped.
TrackingSessionOptions live_tracking_options();

struct LiveLoopOptions {
  /// A's tracking. A start given with `near_spot` finds A among other people.
  TrackingSessionOptions tracking = live_tracking_options();
  ResponseOptions response;
  CompositorOptions compositor;
  /// Places the dual model's room frame in the camera's world (B is drawn where the training
  /// data put them relative to A).
  SceneTransform scene_from_model;
  BodySize b_size = default_body_size();  ///< B's cones (A's: tracking.tracker.body_size)
  /// Every problem, each starting with its field's name.
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument listing every problem.
  void validate() const;
};

class LiveLoop {
 public:
  /// `track_model` is A's motion model (body frame), `background` makes A's silhouettes
  /// (trained; nullptr: the frames are silhouettes); `dual` must outlive the loop. Throws
  /// InvalidArgument for bad options, when the tracking model lacks one of the dual model's A
  /// points, or B's points have no built-in body-vertex mapping.
  LiveLoop(const Camera& camera, MotionModel track_model,
           std::unique_ptr<BackgroundSubtractor> background, const DualHmm& dual,
           LiveLoopOptions options);

  /// One video frame in; the frames whose B is now decided out (possibly none), in order.
  std::vector<LiveFrame> push(const cv::Mat& frame);
  /// The frames still waiting for B (or for A's automatic start), after the decoder has decided
  /// the rest.
  std::vector<LiveFrame> finish();

  const TrackingSession& session() const { return session_; }
  const BodyTracker& tracker() const { return session_.tracker(); }

 private:
  struct Pending {
    LiveFrame out;
    cv::Mat frame;
    cv::Mat mask;
    std::vector<TruncatedCone> a_cones;
  };
  std::vector<GeneratedFrame> respond(std::vector<SessionFrame> tracked);
  void deliver(const std::vector<GeneratedFrame>& generated, std::vector<LiveFrame>& out);

  LiveLoopOptions options_;
  const DualHmm& dual_;
  TrackingSession session_;
  Compositor compositor_;
  ResponseStream stream_;
  VertexMapping b_mapping_;
  std::vector<Eigen::Index> a_columns_;  // dual A point p ← tracker point a_columns_[p]
  SceneTransform model_from_scene_;
  std::deque<Pending> pending_;
  CompositeLayers layers_;
  MotionClip b_frame_;  // one-frame clip for the vertex mapping
};

}  // namespace duet
