// The image region a tracked person can be in at the next frame (beyond the thesis;
// docs/track.md §Region): the outline of the current estimate,
// grown on every side. Foreground outside it — other pedestrians — is not the tracked person.
#pragma once
#include <opencv2/core/types.hpp>
#include <span>

#include "duet/render/body_cones.hpp"
#include "duet/render/body_renderer.hpp"

namespace duet {

/// The bounding box of the cones' projected outline (BodyRenderer::silhouette), grown by
/// `margin` × its width / height on each side (at least `min_grow_px`), clipped to the image.
/// An outline that misses the image gives the whole image (the person is lost: look
/// everywhere). Throws InvalidArgument for a negative or non-finite margin.
cv::Rect follow_region(const BodyRenderer& renderer, std::span<const TruncatedCone> cones,
                       double margin = 0.35, int min_grow_px = 12);

/// `mask` with everything outside `region` set to 0 (a new image; `mask` is not changed).
cv::Mat keep_region(const cv::Mat& mask, const cv::Rect& region);

}  // namespace duet
