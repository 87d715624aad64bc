#include "duet/track/automatic_start.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "duet/io/error.hpp"

namespace duet {

std::vector<std::string> AutomaticStartOptions::problems() const {
  std::vector<std::string> out;
  if (!(window_s >= 0.0) || !std::isfinite(window_s))
    out.push_back(fmt::format("window must be finite and ≥ 0 s, got {}", window_s));
  if (!(min_speed_mm_s >= 0.0) || !std::isfinite(min_speed_mm_s))
    out.push_back(fmt::format("minimum speed must be finite and ≥ 0 mm/s, got {}", min_speed_mm_s));
  if (headings < 1 || headings > 360)
    out.push_back(fmt::format("headings must be in 1..360, got {}", headings));
  return out;
}

void AutomaticStartOptions::validate() const { throw_problems("automatic start", problems()); }

std::optional<SilhouetteFoot> silhouette_foot_pixel(const cv::Mat& mask) {
  if (mask.empty()) return std::nullopt;
  cv::Mat binary;
  if (mask.type() == CV_8U) {
    binary = mask != 0;
  } else if (mask.type() == CV_32F) {
    binary = mask > 0.5f;
  } else {
    throw InvalidArgument("silhouette foot: the mask must be CV_8U or CV_32F");
  }
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  int best = -1;
  int best_area = 0;
  for (int i = 1; i < count; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) > best_area) {
      best_area = stats.at<int>(i, cv::CC_STAT_AREA);
      best = i;
    }
  }
  if (best < 0) return std::nullopt;
  // A silhouette often breaks into pieces (a thin waist, a gap at the knee, a foot apart from
  // its shin). The person is the largest blob together with every blob of at least 2 % of its
  // area whose box overlaps its columns and lies within half its height above or below.
  const cv::Rect largest(
      stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
      stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT));
  std::vector<char> member(static_cast<std::size_t>(count), 0);
  SilhouetteFoot foot;
  foot.box = largest;
  for (int i = 1; i < count; ++i) {
    const cv::Rect box(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                       stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    const bool columns_overlap = box.x < largest.x + largest.width && largest.x < box.x + box.width;
    const int reach = largest.height / 2;
    const bool near_vertically =
        box.y < largest.y + largest.height + reach && largest.y - reach < box.y + box.height;
    if (i == best || (50 * stats.at<int>(i, cv::CC_STAT_AREA) >= best_area && columns_overlap &&
                      near_vertically)) {
      member[static_cast<std::size_t>(i)] = 1;
      foot.area_px += stats.at<int>(i, cv::CC_STAT_AREA);
      foot.box |= box;
    } else {
      foot.other_area_px = std::max(foot.other_area_px, stats.at<int>(i, cv::CC_STAT_AREA));
    }
  }
  // The lowest rows' median column: a swinging arm or a trailing leg moves the box's centre,
  // not the column the feet stand in.
  const int bottom = foot.box.y + foot.box.height;  // one past the last row
  const int rows = std::max(1, static_cast<int>(std::lround(0.05 * foot.box.height)));
  std::vector<int> columns;
  for (int y = bottom - rows; y < bottom; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = foot.box.x; x < foot.box.x + foot.box.width; ++x) {
      if (member[static_cast<std::size_t>(row[x])]) columns.push_back(x);
    }
  }
  std::nth_element(columns.begin(),
                   columns.begin() + static_cast<std::ptrdiff_t>(columns.size() / 2),
                   columns.end());
  // Pixel centres are at integer coordinates: column x covers [x − ½, x + ½], the blob's lowest
  // row ends at bottom − ½.
  foot.foot_px = Eigen::Vector2d(static_cast<double>(columns[columns.size() / 2]), bottom - 0.5);
  return foot;
}

bool foot_pixel_is_reliable(const SilhouetteFoot& foot, cv::Size image) {
  return foot_pixel_is_reliable(foot, image, cv::Rect());
}

bool foot_pixel_is_reliable(const SilhouetteFoot& foot, cv::Size image, const cv::Rect& region) {
  const cv::Rect whole(0, 0, image.width, image.height);
  const cv::Rect r = region.area() > 0 ? (region & whole) : whole;
  const bool clear_of_borders = foot.box.x > r.x && foot.box.x + foot.box.width < r.x + r.width &&
                                foot.box.y + foot.box.height < r.y + r.height;
  return clear_of_borders && 10 * foot.other_area_px < foot.area_px;
}

std::optional<SilhouetteFoot> silhouette_foot(const Camera& camera, const cv::Mat& mask) {
  std::optional<SilhouetteFoot> found = silhouette_foot_pixel(mask);
  if (!found) return std::nullopt;
  SilhouetteFoot& foot = *found;
  try {
    foot.ground_mm = camera.pixel_to_plane(foot.foot_px, 0.0);
  } catch (const NumericalError&) {
    return std::nullopt;  // above the horizon: no floor point
  }
  // The stature: the height on the vertical through the ground point that projects onto the
  // blob's top edge. The image row of (x, h, z) falls monotonically as h rises while the point
  // stays in front of the camera, so bisection on h finds it.
  const double top_row = foot.box.y - 0.5;
  double low = 0.0;
  double high = 4000.0;
  const auto row_at = [&](double h) {
    const Eigen::Vector3d p(foot.ground_mm.x(), h, foot.ground_mm.z());
    if (!(camera.depth(p) > 0.0)) return -std::numeric_limits<double>::infinity();
    return camera.project(p).y();
  };
  if (row_at(high) > top_row) {
    foot.top_height_mm = high;
  } else {
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (low + high);
      (row_at(mid) > top_row ? low : high) = mid;
    }
    foot.top_height_mm = 0.5 * (low + high);
  }
  return foot;
}

AutomaticStart automatic_start(const BodyTracker& tracker,
                               std::span<const TrackingObservation> first_frames, double fps,
                               const AutomaticStartOptions& options) {
  options.validate();
  if (first_frames.empty()) throw InvalidArgument("automatic start: no frames given");
  if (!(fps > 0.0) || !std::isfinite(fps))
    throw InvalidArgument(fmt::format("automatic start: fps must be positive, got {}", fps));
  const std::size_t window = std::min(
      first_frames.size(), static_cast<std::size_t>(std::ceil(options.window_s * fps - 1e-9)) + 1);
  AutomaticStart out;
  std::vector<double> times;
  std::vector<Eigen::Vector2d> ground;
  const TrackingObservation* first = nullptr;
  for (std::size_t f = 0; f < window; ++f) {
    const auto foot = silhouette_foot(tracker.camera(), first_frames[f].silhouette);
    if (!foot) continue;
    if (first == nullptr) {
      first = &first_frames[f];
      out.first_foot = *foot;
    }
    times.push_back(static_cast<double>(f) / fps);
    ground.emplace_back(foot->ground_mm.x(), foot->ground_mm.z());
  }
  if (first == nullptr) {
    throw NumericalError(
        "cannot start tracking: no silhouette in the first frames stands on the floor (empty "
        "masks, or feet above the horizon)");
  }
  out.frames_used = static_cast<int>(ground.size());

  // Least-squares line through the foot points: position at the first frame used, velocity.
  Eigen::Vector2d start = ground.front();
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
  if (ground.size() >= 2) {
    const double n = static_cast<double>(ground.size());
    double mean_t = 0.0;
    Eigen::Vector2d mean_p = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < ground.size(); ++i) {
      mean_t += times[i] / n;
      mean_p += ground[i] / n;
    }
    double stt = 0.0;
    Eigen::Vector2d stp = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < ground.size(); ++i) {
      stt += (times[i] - mean_t) * (times[i] - mean_t);
      stp += (times[i] - mean_t) * (ground[i] - mean_p);
    }
    if (stt > 0.0) velocity = stp / stt;
    start = mean_p + velocity * (times.front() - mean_t);
  }
  out.speed_mm_s = velocity.norm();
  out.heading_from_motion = out.speed_mm_s >= options.min_speed_mm_s && ground.size() >= 2;

  std::vector<double> headings;
  if (out.heading_from_motion) {
    // Heading 0 faces +Z; a turn by h about +Y takes +Z to (sin h, 0, cos h).
    headings.push_back(std::atan2(velocity.x(), velocity.y()));
  } else {
    for (int k = 0; k < options.headings; ++k)
      headings.push_back(
          std::remainder(2.0 * std::numbers::pi * k / options.headings, 2.0 * std::numbers::pi));
  }
  const auto& emission = tracker.model().hmm.emission();
  // One size for every candidate: the silhouette's stature over the model's tallest state
  // (its upright stance). A per-candidate size would let a crouching state, scaled up, explain
  // a standing person's height: size and pose trade off in one view.
  double scale = 1.0;
  if (options.estimate_scale) {
    double tallest = 0.0;
    for (Eigen::Index j = 0; j < emission.states(); ++j) {
      BodyState upright;
      upright.coefficients = emission.state(j).mean();
      const double head =
          tracker.world_vertices(upright).col(static_cast<int>(BodyVertex::HeadTop)).y();
      if (std::isfinite(head)) tallest = std::max(tallest, head);
    }
    if (tallest > 0.0) {
      scale = std::clamp(out.first_foot.top_height_mm / tallest, tracker.options().min_scale,
                         tracker.options().max_scale);
    }
  }
  double best_energy = std::numeric_limits<double>::infinity();
  for (const double heading : headings) {
    for (Eigen::Index j = 0; j < emission.states(); ++j) {
      BodyState s;
      s.x_mm = start.x();
      s.z_mm = start.y();
      s.heading_rad = heading;
      s.coefficients = emission.state(j).mean();
      s.hmm_state = static_cast<int>(j);
      s.scale = scale;
      const double e = tracker.energy(s, *first);
      if (e < best_energy) {
        best_energy = e;
        out.state = s;
      }
    }
  }
  if (!std::isfinite(best_energy)) {
    throw NumericalError("cannot start tracking: every starting body misses the image");
  }
  return out;
}

}  // namespace duet
