// The scene several tracking tests share: CMU 18_01 at 30 frames/s (its added T-pose dropped) and
// a small body-frame motion model of 18_01 and 19_01.
#pragma once

#include "duet/io/clip_ops.hpp"
#include "duet/io/motion_file.hpp"
#include "duet/model/motion_model.hpp"
#include "test_support.hpp"

namespace duet::test {

struct CmuWalk {
  MotionClip clip;    // CMU joints, 30 fps
  MotionModel model;  // body frame, 8 states
};

inline CmuWalk cmu_walk_and_model() {
  CmuWalk walk;
  ReadOptions read;
  read.mm_per_unit = kCmuUnitMm;
  MotionClip a = read_motion(data_dir() / "cmu/18_01.bvh", read).clip;
  MotionClip b = read_motion(data_dir() / "cmu/19_01.bvh", read).clip;
  a = resample(slice_frames(a, 1), 30.0);  // frame 0 is the added T-pose
  b = resample(slice_frames(b, 1), 30.0);
  MotionModelOptions options;
  options.frame = CoordinateFrame::Body;
  options.hmm.states = 8;
  options.hmm.baum_welch.max_iterations = 20;
  walk.model = train_motion_model({a, b}, options);
  walk.clip = a;
  return walk;
}

}  // namespace duet::test
