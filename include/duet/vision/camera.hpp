// The camera model (thesis §5.3.2; docs/vision.md): pinhole with OpenCV's distortion, world in
// millimetres, ground plane y = 0; the camera file format; Zhang calibration; Tsai import.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace duet {

/// A calibrated camera. x_camera = R · x_world + t (t in mm); pixel = K · distort(x_c / z_c).
/// `dist` is OpenCV's (k1, k2, p1, p2, k3). Invariants: width, height > 0; K upper triangular
/// with positive focal lengths; R a rotation (det +1).
struct Camera {
  int width = 0;
  int height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 5, 1> dist = Eigen::Matrix<double, 5, 1>::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  /// Camera-frame coordinates (mm) of a world point.
  Eigen::Vector3d to_camera(const Eigen::Vector3d& world_mm) const { return R * world_mm + t; }
  /// Camera centre in world coordinates (mm).
  Eigen::Vector3d centre_world() const { return -R.transpose() * t; }
  /// Pixel of a world point (with distortion). Points behind the camera give NaN.
  Eigen::Vector2d project(const Eigen::Vector3d& world_mm) const;
  /// Projects many points: columns of `world_mm` in, columns of `pixels` out.
  void project(const Eigen::Ref<const Eigen::Matrix3Xd>& world_mm,
               Eigen::Ref<Eigen::Matrix2Xd> pixels) const;
  /// Depth (camera z, mm) of a world point.
  double depth(const Eigen::Vector3d& world_mm) const { return to_camera(world_mm).z(); }
  /// The point where the ray through a pixel (distortion removed) meets the plane y = height_mm.
  /// Throws NumericalError if the ray is parallel to the plane or meets it behind the camera.
  Eigen::Vector3d pixel_to_plane(const Eigen::Vector2d& pixel, double height_mm = 0.0) const;
};

/// Throws InvalidArgument listing every problem (sizes, singular K, R not a rotation, NaN).
void validate(const Camera& camera, const std::string& what);

/// Camera file (JSON): width, height, K (9 numbers row-major, or 3 rows of 3), dist (5), R (9 or
/// 3×3), t (3, mm). Throws ParseError naming the file and the key.
Camera read_camera(const std::filesystem::path& path);
void write_camera(const std::filesystem::path& path, const Camera& camera);  // atomic

/// Imports a Tsai calibration in the XML layout of the PETS 2009 / OpenTraj files
/// (Geometry, Intrinsic with focal, kappa1, cx, cy, sx; Extrinsic tx..rz). κ1 is converted to
/// the nearest OpenCV radial model by a least-squares fit over the image.
Camera import_tsai_camera(const std::filesystem::path& path);

/// Tsai's camera model (Tsai 1987; R. Willson's reference implementation), as the PETS files
/// store it. World in mm; x_camera = R(rx, ry, rz) · x_world + (tx, ty, tz) with
/// R = Rz(rz) · Ry(ry) · Rx(rx) (angles in radians). Sensor: Xu = f · x_c / z_c (mm);
/// radial distortion on the *distorted* sensor coordinates, Xu = Xd (1 + κ1 (Xd² + Yd²));
/// pixel u = sx · Xd / dpx + cx, v = Yd / dpy + cy.
struct TsaiCalibration {
  int width = 0, height = 0;
  double focal_mm = 0, kappa1_per_mm2 = 0, cx_px = 0, cy_px = 0, sx = 1;
  double dpx_mm = 0, dpy_mm = 0;
  double tx_mm = 0, ty_mm = 0, tz_mm = 0, rx = 0, ry = 0, rz = 0;
};
TsaiCalibration read_tsai_calibration(const std::filesystem::path& path);

/// The fixed change from a Tsai/PETS world (ground z = 0, z up) to duet's (ground y = 0, y up):
/// duet (x, y, z) = PETS (x, z, −y). A proper rotation (det +1), so handedness is kept.
Eigen::Matrix3d duet_from_tsai_world();

/// The OpenCV camera nearest to a Tsai model: K from f, sx, dpx, dpy, cx, cy; R, t composed with
/// duet_from_tsai_world(); κ1 → (k1, k2, k3) fitted (least squares) so that OpenCV's forward
/// distortion reproduces Tsai's inverse mapping over the whole image. `fit_rms_px`, when given,
/// receives the RMS pixel error of that fit over the image grid.
Camera camera_from_tsai(const TsaiCalibration& tsai, double* fit_rms_px = nullptr);

/// Zhang calibration (OpenCV calibrateCamera) from chessboard images.
struct CalibrationResult {
  Camera camera;  ///< extrinsics of the first used view
  double rms_reprojection_px = 0.0;
  std::vector<std::string> used_images;
  std::vector<std::string> rejected_images;  ///< board not found
};
/// The board: its inner corners (a 10 × 7-square board has 9 × 6) and the side of a square.
struct ChessboardOptions {
  int inner_columns = 9;
  int inner_rows = 6;
  double square_mm = 25.0;
  /// Every problem: fewer than 2 × 2 inner corners, a square ≤ 0 mm or not finite.
  std::vector<std::string> problems() const;
  void validate() const;  ///< throws InvalidArgument listing every problem
};
/// Throws InvalidArgument (bad options, fewer than 3 images), IoError (an unreadable image) and
/// NumericalError (fewer than 3 images show the board).
CalibrationResult calibrate_from_chessboards(const std::vector<std::filesystem::path>& images,
                                             const ChessboardOptions& board);

}  // namespace duet
