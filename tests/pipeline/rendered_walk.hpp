// The footage the pipeline tests track: the CMU walk of cmu_walk.hpp (18_01 at 30 frames/s and
// its 8-state body-frame model) rendered as exact silhouettes through a 320×240 camera at the
// walker's side.
#pragma once

#include <opencv2/core/mat.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "../track/cmu_walk.hpp"
#include "duet/body/body_model.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/vision/camera_rig.hpp"

namespace duet::test {

struct RenderedWalk {
  MotionClip clip;              // CMU joints, 30 fps
  MotionModel model;            // body frame
  Camera camera;                // f = 300 px, 2.5 m to the side and 3.5 m ahead of the walker
  MotionClip truth;             // the 20 body vertices of `clip`
  Eigen::Vector3d root_mm;      // the pelvis at frame 0
  std::vector<cv::Mat> frames;  // white-on-black silhouettes, CV_8U
  std::vector<cv::Rect> boxes;  // each silhouette's bounding box
};

/// The first `frames` frames; `distractor` (when not empty) is drawn into every frame as
/// another person's blob.
inline RenderedWalk rendered_walk(int frames, const cv::Rect& distractor = {}) {
  RenderedWalk walk;
  CmuWalk cmu = cmu_walk_and_model();
  walk.clip = std::move(cmu.clip);
  walk.model = std::move(cmu.model);
  const MotionClip& a = walk.clip;
  walk.root_mm = a.point(0, a.index_of("Hips"));
  walk.camera =
      look_at_camera(320, 240, 300.0, walk.root_mm + Eigen::Vector3d(2500.0, 400.0, 3500.0),
                     Eigen::Vector3d(walk.root_mm.x(), 900.0, walk.root_mm.z()));
  walk.truth = body_vertices(a, *find_vertex_mapping(a.point_names));
  const BodyRenderer renderer(walk.camera);
  for (int f = 0; f < frames; ++f) {
    cv::Mat mask =
        renderer.silhouette(body_cones(body_vertex_matrix(walk.truth, f), default_body_size()));
    walk.boxes.push_back(cv::boundingRect(mask));
    if (distractor.area() > 0) mask(distractor).setTo(255);
    walk.frames.push_back(mask);
  }
  return walk;
}

}  // namespace duet::test
