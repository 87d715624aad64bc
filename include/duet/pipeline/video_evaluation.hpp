// The tracker scored on real video against annotated people (MOTChallenge ground truth,
// duet/io/mot_truth.hpp): every person tracked by itself (track_footage) from their first box
// over their whole annotated stay, as `duet track --roi <box grown 30 %> --follow 0.35` with an
// automatic start does, and each frame scored by the pelvis's ground position against the
// annotated one (m) and by the IoU of the projected body's bounding box with the annotated box.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <opencv2/core/types.hpp>
#include <optional>
#include <string>
#include <vector>

#include "duet/io/mot_truth.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/pipeline/footage_tracking.hpp"
#include "duet/render/body_cones.hpp"
#include "duet/track/automatic_start.hpp"
#include "duet/vision/camera.hpp"

namespace duet {

/// The session `duet track --follow 0.35` runs: the region follows the person with a margin of
/// 0.35, the start is found in the first frames.
FootageTrackingOptions default_video_evaluation_tracking();

struct VideoEvaluationOptions {
  /// The footage and how each person is tracked (background model, tracker, follow margin).
  /// Per person its start_frame, max_frames and session.region are set here; session.start must
  /// be empty (every person starts by itself). Frame rate: `fps` when `fps_overrides_video`,
  /// else the truth's (seqinfo.ini), else the video header's.
  FootageTrackingOptions tracking = default_video_evaluation_tracking();
  /// The first region: the person's first scored box with its width and height grown by this
  /// share (0.3: 130 % of the box, centred on it), clipped to the image.
  double roi_growth = 0.3;
  /// A frame whose ground error exceeds this (m) is "off".
  double off_error_m = 1.5;
  /// Track at most this many frames of each person's stay (0: the whole stay).
  long max_frames = 0;
  /// The persons tracked (ids of the truth); empty: every person with a scored box.
  std::vector<long> persons;
  /// The truth's world in duet's (duet = M · truth · mm_per_truth_unit): PETS/Tsai's z-up world
  /// by default (duet_from_tsai_world), in metres.
  Eigen::Matrix3d duet_from_truth_world = duet_from_tsai_world();
  double mm_per_truth_unit = 1000.0;
  /// Persons tracked at once (0: the hardware's cores). Each person's tracker gets the threads
  /// left over (at least one); the numbers do not depend on either.
  int threads = 0;
  std::vector<std::string> problems() const;
  void validate() const;  ///< throws InvalidArgument listing every problem
};

/// One frame of a person's stay.
struct ScoredFrame {
  long frame = 0;       ///< 1-based frame of the video (the truth's numbering)
  bool scored = false;  ///< an annotated box not flagged ignore
  /// Ground distance (m) between the estimated pelvis, dropped onto the floor, and the
  /// annotated position; NaN where not scored.
  double ground_error_m = 0.0;
  /// IoU of the projected body's bounding box (clipped to the image) with the annotated box
  /// (clipped too); NaN where not scored.
  double iou = 0.0;
  Eigen::Vector2d estimate_ground;   ///< pelvis on the floor, truth's x, y (truth unit)
  Eigen::Vector2d truth_ground;      ///< the annotation's x, y; NaN without a box
  cv::Rect2d estimate_box;           ///< px; empty when the body is out of view
  cv::Rect2d truth_box;              ///< px, as annotated; empty without a box
  std::vector<TruncatedCone> cones;  ///< the estimate's cones (world mm), for drawing
};

/// One person's track and scores. Means, median and maximum are over the scored frames.
struct PersonScore {
  long id = 0;
  long first_frame = 0;             ///< 1-based: the first scored box
  long last_frame = 0;              ///< the last annotated box (or first_frame + max_frames − 1)
  std::vector<ScoredFrame> frames;  ///< first_frame … last_frame, in order
  long scored_frames = 0;
  double mean_ground_error_m = 0.0;
  double median_ground_error_m = 0.0;
  double max_ground_error_m = 0.0;
  long worst_frame = 0;  ///< the frame of the maximum
  long frames_off = 0;   ///< scored frames more than off_error_m off
  double mean_iou = 0.0;
  /// The track ended off the person: the last scored frame is more than off_error_m off.
  bool lost = false;
  std::optional<AutomaticStart> start;
  double tracking_seconds = 0.0;
};

struct VideoEvaluation {
  std::vector<PersonScore> persons;  ///< by id
  double fps = 0.0;                  ///< the rate the footage was tracked at
  std::string fps_source;            ///< "option", "truth" or "video"
  long scored_frames = 0;
  /// Over all scored frames of all persons (a frame-weighted mean).
  double mean_ground_error_m = 0.0;
  double median_ground_error_m = 0.0;
  double max_ground_error_m = 0.0;
  double mean_iou = 0.0;
  long frames_off = 0;
  /// The mean of the persons' means (every person weighs the same).
  double mean_of_person_means_m = 0.0;
};

struct VideoEvaluationProgress {
  long frames_done = 0;  ///< over all persons
  long frames_total = 0;
  int persons_done = 0;
  int persons_total = 0;
};

/// Called after every tracked frame of any person, one call at a time (from worker threads).
using VideoEvaluationCallback = std::function<void(const VideoEvaluationProgress&)>;

/// Tracks and scores every chosen person. Throws InvalidArgument (bad options; a chosen id the
/// truth lacks or whose boxes are all ignored; a box past the video's end), the footage's and
/// the tracker's errors (a person's NumericalError names the person).
VideoEvaluation evaluate_video_tracking(const Camera& camera, const MotionModel& model,
                                        const MotTruth& truth,
                                        const VideoEvaluationOptions& options,
                                        const VideoEvaluationCallback& on_progress = {});

/// Intersection over union of two boxes (px); 0 when either is empty or they do not meet.
double box_iou(const cv::Rect2d& a, const cv::Rect2d& b);

/// Ground distance (in the truth's unit) between a duet world point (mm), dropped onto the floor
/// y = 0, and the truth's point mapped into duet's world (duet = M · truth · mm_per_unit),
/// dropped onto the floor too.
double ground_error(const Eigen::Vector3d& world_mm, const Eigen::Vector3d& truth,
                    const Eigen::Matrix3d& duet_from_truth, double mm_per_truth_unit);

/// The box grown by `growth` of its width and height (centred), rounded outwards to whole
/// pixels and clipped to [0, width) × [0, height).
cv::Rect grown_region(const cv::Rect2d& box, double growth, int width, int height);

}  // namespace duet
