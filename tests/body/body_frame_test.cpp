// The one coordinate-frame enum and its spellings, and body_from_room on a hand-made person: the
// root at (1000, 900, 2000) facing +X goes to the vertical axis facing +Z, height kept.
#include "duet/body/body_frame.hpp"

#include <gtest/gtest.h>

#include "duet/io/error.hpp"

namespace duet {
namespace {

TEST(BodyFrameTest, SpellingsRoundTripAndUnknownOnesAreRefused) {
  for (CoordinateFrame c : {CoordinateFrame::Room, CoordinateFrame::Body}) {
    EXPECT_EQ(parse_coordinate_frame(to_string(c)), c);
  }
  EXPECT_EQ(to_string(CoordinateFrame::Body), "body");
  EXPECT_THROW(parse_coordinate_frame("relative "), InvalidArgument);
  EXPECT_THROW(parse_coordinate_frame(""), InvalidArgument);
}

TEST(BodyFrameTest, ARootFacingPlusXGoesToTheAxisFacingPlusZ) {
  MotionClip a;
  a.point_names = {"root", "lsho", "rsho"};
  a.fps = 30.0;
  a.positions_mm.resize(1, 9);
  // Facing +X with Y up, the person's left is −Z (right-handed: left = up × forward).
  a.positions_mm << 1000, 900, 2000, 1000, 1400, 1800, 1000, 1400, 2200;
  BodyFrameSpec spec{"root", "lsho", "rsho", 1};
  const SceneTransform t = body_from_room(a, 0, spec);
  const Eigen::VectorXd moved = transformed_pose(a.positions_mm.row(0).transpose(), t);
  EXPECT_NEAR(moved(0), 0.0, 1e-9);    // root on the vertical axis
  EXPECT_NEAR(moved(1), 900.0, 1e-9);  // height kept
  EXPECT_NEAR(moved(2), 0.0, 1e-9);
  // Facing +Z, the left is up × forward = Y × Z = +X.
  EXPECT_NEAR(moved(3), 200.0, 1e-9);
  EXPECT_NEAR(moved(5), 0.0, 1e-9);
  EXPECT_NEAR(moved(6), -200.0, 1e-9);
  spec.heading_frames = 0;
  EXPECT_THROW(body_from_room(a, 0, spec), InvalidArgument);
}

}  // namespace
}  // namespace duet
