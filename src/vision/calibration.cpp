// Zhang calibration from chessboard images through OpenCV (thesis §5.3.2).
#include <fmt/format.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "duet/io/error.hpp"
#include "duet/vision/camera.hpp"

namespace duet {

std::vector<std::string> ChessboardOptions::problems() const {
  std::vector<std::string> out;
  if (inner_columns < 2 || inner_rows < 2)
    out.push_back(
        fmt::format("inner corners must be at least 2×2, got {}×{}", inner_columns, inner_rows));
  if (!(square_mm > 0.0) || !std::isfinite(square_mm))
    out.push_back(fmt::format("square size must be finite and > 0 mm, got {}", square_mm));
  return out;
}

void ChessboardOptions::validate() const { throw_problems("chessboard", problems()); }

CalibrationResult calibrate_from_chessboards(const std::vector<std::filesystem::path>& images,
                                             const ChessboardOptions& options) {
  std::vector<std::string> problems = options.problems();
  if (images.size() < 3)
    problems.push_back(
        fmt::format("Zhang's method needs at least 3 views, got {} images", images.size()));
  throw_problems("calibrate", problems);
  const int inner_columns = options.inner_columns, inner_rows = options.inner_rows;
  const double square_mm = options.square_mm;

  const cv::Size pattern(inner_columns, inner_rows);
  std::vector<cv::Point3f> board;
  for (int r = 0; r < inner_rows; ++r) {
    for (int c = 0; c < inner_columns; ++c) {
      board.emplace_back(static_cast<float>(c * square_mm), static_cast<float>(r * square_mm),
                         0.0f);
    }
  }
  CalibrationResult result;
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  cv::Size size;
  for (const auto& path : images) {
    const cv::Mat grey = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    if (grey.empty()) {
      if (!std::filesystem::exists(path))
        throw IoError(fmt::format("{}: no such image", path.string()));
      throw ParseError(path.string(), {}, "an image OpenCV can read");
    }
    if (size.empty()) size = grey.size();
    if (grey.size() != size) {
      throw InvalidArgument(
          fmt::format("{}: image is {}×{}, the first was {}×{}; all views must be one camera",
                      path.string(), grey.cols, grey.rows, size.width, size.height));
    }
    std::vector<cv::Point2f> corners;
    const bool found = cv::findChessboardCorners(
        grey, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (!found) {
      result.rejected_images.push_back(path.string());
      continue;
    }
    // 11×11 window: OpenCV's sample setting for boards whose squares are ≥ 20 px.
    cv::cornerSubPix(grey, corners, cv::Size(11, 11), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 1e-3));
    image_points.push_back(std::move(corners));
    object_points.push_back(board);
    result.used_images.push_back(path.string());
  }
  if (image_points.size() < 3) {
    throw NumericalError(fmt::format(
        "calibrate: the {}×{} board was found in only {} of {} images; at least 3 are needed",
        inner_columns, inner_rows, image_points.size(), images.size()));
  }
  cv::Mat k_cv, dist_cv;
  std::vector<cv::Mat> rvecs, tvecs;
  result.rms_reprojection_px =
      cv::calibrateCamera(object_points, image_points, size, k_cv, dist_cv, rvecs, tvecs);
  Camera& cam = result.camera;
  cam.width = size.width;
  cam.height = size.height;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) cam.K(i, j) = k_cv.at<double>(i, j);
  for (int i = 0; i < 5; ++i) cam.dist[i] = dist_cv.at<double>(i);
  cv::Mat rotation;
  cv::Rodrigues(rvecs.front(), rotation);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) cam.R(i, j) = rotation.at<double>(i, j);
  for (int i = 0; i < 3; ++i) cam.t[i] = tvecs.front().at<double>(i);
  return result;
}

}  // namespace duet
