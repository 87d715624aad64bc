// The live loop of SPEC §10 (issue #6): for every video frame, in order, a silhouette from the
// background model, the tracked pose of the real person A (annealed particle filter), B's answer
// from the streaming response decoder, and B composited into the frame — each stage timed
// against the 33 ms budget of 30 frames/s. B's frame f is decided some frames after A's frame
// f arrived (the windowed decoder's look-ahead), so the loop holds the frames in between and
// hands each composite out as soon as its B frame exists.
#pragma once
#include <Eigen/Core>
#include <deque>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "duet/decode/response.hpp"
#include "duet/io/body_model.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/model/dual_hmm.hpp"
#include "duet/render/compositor.hpp"
#include "duet/track/body_tracker.hpp"
#include "duet/vision/background.hpp"

namespace duet::cli {

/// Milliseconds one frame spent in each stage (wall clock, steady_clock).
struct LiveStageTimes {
  double silhouette_ms = 0.0;
  double track_ms = 0.0;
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

/// What the loop is made of. `scene_from_model` places the dual model's room frame in the
/// camera's world (B is drawn where the training data put them relative to A).
struct LiveLoopParts {
  Camera camera;
  std::unique_ptr<BodyTracker> tracker;
  const DualHmm* dual = nullptr;
  ResponseOptions response;
  CompositorOptions compositor;
  std::unique_ptr<BackgroundSubtractor> background;
  SceneTransform scene_from_model;
  BodySize a_size = default_body_size();
  BodySize b_size = default_body_size();
  /// The ROI of frame t + 1 is A's projected outline at frame t grown by this share of its size
  /// on every side (and at least 12 px): the silhouette outside it (other pedestrians) is dropped.
  double roi_margin = 0.35;
};

class LiveLoop {
 public:
  /// Throws InvalidArgument when the tracker's points lack one of the dual model's A points, or
  /// B's points have no built-in body-vertex mapping.
  explicit LiveLoop(LiveLoopParts parts);

  /// Starts the track as `duet track --init x,z,heading` does: the pose from the silhouette of
  /// `first_frame` near the ground spot (BodyTracker::state_from_silhouette), the ground position
  /// and heading as given. The ROI of the first frame is the outline of that start pose.
  /// Throws NumericalError when no silhouette is found there.
  void initialise(const cv::Mat& first_frame, double x_mm, double z_mm, double heading_rad);
  /// One video frame in; the frames whose B is now decided out (possibly none), in order.
  std::vector<LiveFrame> push(const cv::Mat& frame);
  /// The frames still waiting for B, after the decoder has decided the rest.
  std::vector<LiveFrame> finish();

  const BodyTracker& tracker() const { return *parts_.tracker; }

 private:
  struct Pending {
    LiveFrame out;
    cv::Mat frame;
    cv::Mat mask;
    std::vector<TruncatedCone> a_cones;
  };
  void deliver(const std::vector<GeneratedFrame>& generated, std::vector<LiveFrame>& out);
  cv::Rect roi_around(const std::vector<TruncatedCone>& cones) const;

  LiveLoopParts parts_;
  Compositor compositor_;
  ResponseStream stream_;
  VertexMapping b_mapping_;
  std::vector<Eigen::Index> a_columns_;  // dual A point p ← tracker point a_columns_[p]
  SceneTransform model_from_scene_;
  std::deque<Pending> pending_;
  CompositeLayers layers_;
  MotionClip b_frame_;  // one-frame clip for the vertex mapping
  cv::Rect next_roi_;
  long pushed_ = 0;
};

}  // namespace duet::cli
