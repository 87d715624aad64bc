// Starting a track with no known first pose (beyond the thesis; docs/track.md §Start-up): the
// person's ground position from the silhouette's foot point through the calibrated camera (the ray
// of the blob's lowest pixels meets the floor y = 0), the heading from the direction that foot
// point moves over the first frames, or, for a person who stands still, the best of a few
// headings and HMM states by the tracker's own energy.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "duet/track/body_tracker.hpp"
#include "duet/vision/camera.hpp"

namespace duet {

/// Where a silhouette stands. The person is the largest 8-connected blob with the pieces it
/// broke into (blobs of ≥ 2 % of its area overlapping its columns, within half its height).
/// `foot_px`: the median column of the person's pixels in the lowest rows (the bottom 5 % of
/// its height, at least one row) and its bottom edge (the last row's lower pixel boundary);
/// `ground_mm` that pixel's ray on the floor y = 0 (world mm); `box` the bounding box;
/// `top_height_mm` the height above `ground_mm` at which the vertical through it projects onto the
/// blob's top edge (the person's stature seen from this camera, mm).
struct SilhouetteFoot {
  Eigen::Vector2d foot_px = Eigen::Vector2d::Zero();
  Eigen::Vector3d ground_mm = Eigen::Vector3d::Zero();
  cv::Rect box;
  double top_height_mm = 0.0;
  int area_px = 0;
  /// The largest blob not counted as the person (0 when there is none): another person, a
  /// shadow or a background error the foot point may belong to instead.
  int other_area_px = 0;
};

/// The image part of silhouette_foot: `foot_px`, `box`, `area_px`, `other_area_px` (no camera:
/// `ground_mm` and `top_height_mm` stay 0). nullopt when the mask is empty.
std::optional<SilhouetteFoot> silhouette_foot_pixel(const cv::Mat& mask);

/// Whether a foot pixel can be trusted to be where the person stands: the person's box is
/// clear of the image's left, right and bottom borders (a person cut off there has their lowest
/// visible row above their feet) and no other blob holds a tenth of the person's area or more
/// (two people, or a large false foreground region, leave it unclear whose feet these are).
/// An occluded foot is not seen in a mask; the tracker's foot term is robust for that reason.
bool foot_pixel_is_reliable(const SilhouetteFoot& foot, cv::Size image);
/// The same where the silhouette was cut to `region` (px; empty: the whole image): a blob that
/// touches the region's left, right or bottom edge may go on beyond it, so its lowest pixel is
/// not the foot's.
bool foot_pixel_is_reliable(const SilhouetteFoot& foot, cv::Size image, const cv::Rect& region);

/// The foot of the person in `mask` (CV_8U: non-zero is person; CV_32F: > 0.5 is person). nullopt
/// when the mask is empty or the foot pixel's ray misses the floor (above the horizon).
std::optional<SilhouetteFoot> silhouette_foot(const Camera& camera, const cv::Mat& mask);

struct AutomaticStartOptions {
  /// Seconds of footage over which the foot point's motion gives the heading (the frames used
  /// are the first ⌈window_s · fps⌉ + 1 passed in, those with a foot).
  double window_s = 0.5;
  /// Below this ground speed (least-squares fit of the foot points over the window) the person
  /// counts as standing and the heading is the best of `headings` by energy. A walker moves at
  /// 1–1.5 m/s; the foot point of one standing still wobbles by the swing of a leg.
  double min_speed_mm_s = 300.0;
  int headings = 8;  ///< evenly spaced headings tried when standing
  /// The size from the silhouette: the blob's stature seen (SilhouetteFoot::top_height_mm) over
  /// the head-top height of the model's tallest HMM state mean (its upright stance), kept
  /// inside the tracker's scale bounds, for every candidate. false: the model's size (1).
  bool estimate_scale = true;
  /// Every problem: a window or minimum speed negative or not finite, headings outside 1..360.
  std::vector<std::string> problems() const;
  void validate() const;  ///< throws InvalidArgument listing every problem
};

/// The start and how it was found.
struct AutomaticStart {
  BodyState state;
  bool heading_from_motion = false;
  double speed_mm_s = 0.0;    ///< ground speed of the fitted foot-point track
  int frames_used = 0;        ///< frames with a foot inside the window
  SilhouetteFoot first_foot;  ///< the foot of the first frame with one
};

/// The start for `tracker` from its first observations (at `fps` frames/s; at least one).
/// Ground position: the fitted foot-point track at the first frame; height 0. Size: as
/// `estimate_scale`. Pose: of the HMM states' mean poses (and, when standing, of the headings),
/// the one of lowest energy on the first frame. Throws NumericalError when no observation holds a
/// silhouette that meets the floor, InvalidArgument for bad options or no observations.
AutomaticStart automatic_start(const BodyTracker& tracker,
                               std::span<const TrackingObservation> first_frames, double fps,
                               const AutomaticStartOptions& options = {});

}  // namespace duet
