#include "duet/track/follow_region.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "duet/io/error.hpp"

namespace duet {

cv::Rect follow_region(const BodyRenderer& renderer, std::span<const TruncatedCone> cones,
                       double margin, int min_grow_px) {
  if (!(margin >= 0.0) || !std::isfinite(margin) || min_grow_px < 0)
    throw InvalidArgument(fmt::format(
        "follow region: margin must be finite and ≥ 0 and the minimum growth ≥ 0 (got {}, {})",
        margin, min_grow_px));
  const cv::Rect image(0, 0, renderer.camera().width, renderer.camera().height);
  const cv::Rect box = cv::boundingRect(renderer.silhouette(cones));
  if (box.area() == 0) return image;
  const int grow_x = std::max(min_grow_px, static_cast<int>(margin * box.width));
  const int grow_y = std::max(min_grow_px, static_cast<int>(margin * box.height));
  return cv::Rect(box.x - grow_x, box.y - grow_y, box.width + 2 * grow_x, box.height + 2 * grow_y) &
         image;
}

cv::Mat keep_region(const cv::Mat& mask, const cv::Rect& region) {
  cv::Mat kept = cv::Mat::zeros(mask.size(), mask.type());
  const cv::Rect inside = region & cv::Rect(0, 0, mask.cols, mask.rows);
  if (inside.area() > 0) mask(inside).copyTo(kept(inside));
  return kept;
}

}  // namespace duet
