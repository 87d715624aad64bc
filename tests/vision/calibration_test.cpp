// Zhang calibration on OpenCV's sample chessboards, against the intrinsics OpenCV ships.
#include <gtest/gtest.h>

#include "duet/io/error.hpp"
#include "duet/vision/camera.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

std::vector<std::filesystem::path> left_images() {
  std::vector<std::filesystem::path> images;
  for (const char* n :
       {"01", "02", "03", "04", "05", "06", "07", "08", "09", "11", "12", "13", "14"}) {
    images.push_back(test::data_dir() / "calib/opencv_chessboards" /
                     (std::string("left") + n + ".jpg"));
  }
  return images;
}

TEST(Calibration, OpenCvSampleBoardsRecoverShippedIntrinsics) {
  DUET_REQUIRE_DATA("calib/opencv_chessboards/left01.jpg");
  const CalibrationResult r =
      calibrate_from_chessboards(left_images(), ChessboardOptions{9, 6, 25.0});
  EXPECT_EQ(r.used_images.size() + r.rejected_images.size(), 13u);
  EXPECT_GE(r.used_images.size(), 12u);
  EXPECT_LT(r.rms_reprojection_px, 0.5);  // the target for a calibration
  // left_intrinsics.yml (OpenCV's calibration sample, same 13 views, but with the aspect ratio
  // fixed to 1): fx = fy = 535.9, cx = 342.3, cy = 235.6. Freeing the aspect ratio moves the
  // focal lengths by well under 1 % and the centre by a few pixels on these views.
  EXPECT_NEAR(r.camera.K(0, 0), 535.916, 0.01 * 535.916);
  EXPECT_NEAR(r.camera.K(1, 1), 535.916, 0.01 * 535.916);
  EXPECT_NEAR(r.camera.K(0, 2), 342.283, 5.0);
  EXPECT_NEAR(r.camera.K(1, 2), 235.571, 5.0);
  EXPECT_NEAR(r.camera.dist[0], -0.266, 0.05);  // the dominant radial term, same sign and size
  EXPECT_EQ(r.camera.width, 640);
  EXPECT_EQ(r.camera.height, 480);
  EXPECT_NO_THROW(validate(r.camera, "calibrated"));
  // Extrinsics of the first view: the board is in front of the camera, ~0.3–0.4 m away
  // (left_intrinsics.yml's first translation is (−0.075, −0.109, 0.400) m).
  EXPECT_NEAR(r.camera.t.z(), 400.0, 40.0);
}

TEST(Calibration, RejectsBadOptionsAllAtOnce) {
  try {
    calibrate_from_chessboards({}, ChessboardOptions{1, 6, -2.0});
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("inner corners"), std::string::npos) << m;
    EXPECT_NE(m.find("square size"), std::string::npos) << m;
    EXPECT_NE(m.find("at least 3 views"), std::string::npos) << m;
  }
}

TEST(Calibration, UnreadableImagesAreClearErrors) {
  test::TempDir dir;
  test::write_text(dir / "a.png", "not an image");
  EXPECT_THROW(calibrate_from_chessboards({dir / "a.png", dir / "a.png", dir / "a.png"},
                                          ChessboardOptions{}),
               ParseError);
  EXPECT_THROW(calibrate_from_chessboards({dir / "x.png", dir / "y.png", dir / "z.png"},
                                          ChessboardOptions{}),
               IoError);
}

}  // namespace
}  // namespace duet
