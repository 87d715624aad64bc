// Cameras made without a calibration (camera_rig.hpp): the crop of a distorted camera sees the
// same world points at the original pixels minus the crop's corner.
#include "duet/vision/camera_rig.hpp"

#include <gtest/gtest.h>

#include "duet/io/error.hpp"

namespace duet {
namespace {

Camera distorted_camera() {
  Camera c =
      look_at_camera(640, 480, 500.0, Eigen::Vector3d(0, 1500, -4000), Eigen::Vector3d(0, 900, 0));
  c.dist << -0.2, 0.05, 0.001, -0.002, 0.0;
  return c;
}

TEST(CroppedCamera, SeesTheSamePointsShiftedByTheCorner) {
  const Camera full = distorted_camera();
  const cv::Rect crop(100, 60, 320, 240);
  const Camera part = cropped_camera(full, crop);
  EXPECT_EQ(part.width, 320);
  EXPECT_EQ(part.height, 240);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 900, 0), Eigen::Vector3d(400, 200, 300),
                                   Eigen::Vector3d(-700, 1700, -500)}) {
    const Eigen::Vector2d a = full.project(p);
    const Eigen::Vector2d b = part.project(p);
    EXPECT_NEAR(b.x(), a.x() - 100.0, 1e-9);
    EXPECT_NEAR(b.y(), a.y() - 60.0, 1e-9);
  }
}

TEST(CroppedCamera, RejectsCropsOutsideTheImage) {
  const Camera full = distorted_camera();
  EXPECT_THROW(cropped_camera(full, cv::Rect(0, 0, 0, 10)), InvalidArgument);
  EXPECT_THROW(cropped_camera(full, cv::Rect(400, 0, 300, 10)), InvalidArgument);
  EXPECT_THROW(cropped_camera(full, cv::Rect(-1, 0, 30, 10)), InvalidArgument);
}

}  // namespace
}  // namespace duet
