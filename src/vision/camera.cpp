// Camera projection (OpenCV's distortion model, in Eigen), ray casting onto a horizontal plane,
// validation and the JSON camera file (docs/vision.md §Camera).
#include "duet/vision/camera.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <sstream>

#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"

namespace duet {
namespace {

// The one projection kernel both project() overloads use: OpenCV's pinhole + (k1, k2, p1, p2, k3)
// model, written out so that projecting a point costs a few dozen flops and no allocation.
inline Eigen::Vector2d project_camera_point(const Camera& c, const Eigen::Vector3d& p) {
  if (!(p.z() > 0.0)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan};
  }
  const double x = p.x() / p.z();
  const double y = p.y() / p.z();
  const double k1 = c.dist[0], k2 = c.dist[1], p1 = c.dist[2], p2 = c.dist[3], k3 = c.dist[4];
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  return {c.K(0, 0) * xd + c.K(0, 1) * yd + c.K(0, 2), c.K(1, 1) * yd + c.K(1, 2)};
}

std::vector<std::string> camera_problems(const Camera& c) {
  std::vector<std::string> problems;
  if (c.width <= 0) problems.push_back(fmt::format("width must be > 0 (got {})", c.width));
  if (c.height <= 0) problems.push_back(fmt::format("height must be > 0 (got {})", c.height));
  const bool finite = c.K.allFinite() && c.R.allFinite() && c.t.allFinite() && c.dist.allFinite();
  if (!finite) {
    problems.push_back("K, R, t and dist must be finite numbers (found NaN or infinity)");
    return problems;  // the checks below are meaningless on NaN
  }
  if (c.K(1, 0) != 0.0 || c.K(2, 0) != 0.0 || c.K(2, 1) != 0.0 || c.K(2, 2) != 1.0) {
    problems.push_back("K must be upper triangular with K(2,2) = 1");
  }
  if (!(c.K(0, 0) > 0.0) || !(c.K(1, 1) > 0.0)) {
    problems.push_back(
        fmt::format("K is singular or flipped: focal lengths fx = {}, fy = {} must be > 0",
                    c.K(0, 0), c.K(1, 1)));
  }
  // 1e-6 accepts rotations stored with ~7 significant digits but rejects any real scaling/shear.
  const double orthogonality = (c.R.transpose() * c.R - Eigen::Matrix3d::Identity()).norm();
  if (orthogonality > 1e-6 || c.R.determinant() < 0.0) {
    problems.push_back(
        fmt::format("R is not a rotation (|RᵀR − I| = {:.3g}, det R = {:.6g}; need 0 and +1)",
                    orthogonality, c.R.determinant()));
  }
  return problems;
}

std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& part : parts) out += (out.empty() ? "" : "; ") + part;
  return out;
}

// Reads `count` finite numbers from key `key`, flat or as rows of `row_length`.
std::vector<double> read_numbers(const nlohmann::json& doc, const std::string& path,
                                 const std::string& key, std::size_t count,
                                 std::size_t row_length) {
  if (!doc.contains(key)) throw ParseError(path, {}, fmt::format("missing key '{}'", key));
  const auto& value = doc.at(key);
  const std::string shape = row_length == count
                                ? fmt::format("{} numbers", count)
                                : fmt::format("{} numbers (row-major) or {} rows of {}", count,
                                              count / row_length, row_length);
  auto fail = [&](const std::string& got) {
    throw ParseError(path, {}, fmt::format("key '{}': expected {}, got {}", key, shape, got));
  };
  if (!value.is_array()) fail(std::string("a ") + value.type_name());
  std::vector<double> numbers;
  auto take = [&](const nlohmann::json& v) {
    if (!v.is_number()) {
      // nlohmann writes NaN and infinity as null, so a null here is what a NaN became.
      fail(v.is_null() ? "null (NaN?)" : std::string("a ") + v.type_name());
    }
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail("a non-finite number");
    numbers.push_back(x);
  };
  const bool nested = !value.empty() && value.front().is_array();
  if (nested && row_length != count) {
    if (value.size() != count / row_length) fail(fmt::format("{} rows", value.size()));
    for (const auto& row : value) {
      if (!row.is_array() || row.size() != row_length) {
        fail(fmt::format("a row of {}", row.is_array() ? row.size() : 0));
      }
      for (const auto& v : row) take(v);
    }
  } else {
    if (value.size() != count) fail(fmt::format("{} values", value.size()));
    for (const auto& v : value) take(v);
  }
  return numbers;
}

int read_size(const nlohmann::json& doc, const std::string& path, const std::string& key) {
  if (!doc.contains(key)) throw ParseError(path, {}, fmt::format("missing key '{}'", key));
  const auto& v = doc.at(key);
  if (!v.is_number_integer()) {
    throw ParseError(path, {}, fmt::format("key '{}': expected an integer number of pixels", key));
  }
  return v.get<int>();
}

}  // namespace

Eigen::Vector2d Camera::project(const Eigen::Vector3d& world_mm) const {
  return project_camera_point(*this, to_camera(world_mm));
}

void Camera::project(const Eigen::Ref<const Eigen::Matrix3Xd>& world_mm,
                     Eigen::Ref<Eigen::Matrix2Xd> pixels) const {
  if (pixels.cols() != world_mm.cols()) {
    throw DimensionError("Camera::project: pixel columns", world_mm.cols(), pixels.cols());
  }
  for (Eigen::Index i = 0; i < world_mm.cols(); ++i) {
    pixels.col(i) = project_camera_point(*this, R * world_mm.col(i) + t);
  }
}

Eigen::Vector3d Camera::pixel_to_plane(const Eigen::Vector2d& pixel, double height_mm) const {
  // OpenCV's undistortPoints ignores K's skew K(0,1); remove it here so that the pixel is the
  // inverse of project(), which honours it.
  Eigen::Matrix3d k_no_skew = K;
  k_no_skew(0, 1) = 0.0;
  const double u_no_skew = pixel.x() - K(0, 1) * (pixel.y() - K(1, 2)) / K(1, 1);
  cv::Mat k_cv, dist_cv;
  cv::eigen2cv(k_no_skew, k_cv);
  cv::eigen2cv(Eigen::Matrix<double, 5, 1>(dist), dist_cv);
  std::vector<cv::Point2d> in{{u_no_skew, pixel.y()}}, out;
  // OpenCV's default is 5 fixed-point iterations (≈1e-3 px on strong distortion); iterate to
  // convergence so that project(pixel_to_plane(p)) returns p.
  cv::undistortPoints(
      in, out, k_cv, dist_cv, cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-14));
  const Eigen::Vector3d direction_world = R.transpose() * Eigen::Vector3d(out[0].x, out[0].y, 1.0);
  const Eigen::Vector3d origin = centre_world();
  if (std::abs(direction_world.y()) < 1e-12 * direction_world.norm()) {
    throw NumericalError(fmt::format("pixel ({}, {}): its ray is parallel to the plane y = {} mm",
                                     pixel.x(), pixel.y(), height_mm));
  }
  const double s = (height_mm - origin.y()) / direction_world.y();
  if (!(s > 0.0)) {
    throw NumericalError(fmt::format(
        "pixel ({}, {}): its ray meets the plane y = {} mm behind the camera (above the horizon)",
        pixel.x(), pixel.y(), height_mm));
  }
  return origin + s * direction_world;
}

void validate(const Camera& camera, const std::string& what) {
  const auto problems = camera_problems(camera);
  if (!problems.empty()) {
    throw InvalidArgument(fmt::format("{}: invalid camera: {}", what, join(problems)));
  }
}

Camera read_camera(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path);
  if (!in) throw IoError(fmt::format("{}: cannot open camera file", name));
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw ParseError(name, FileLocation{std::nullopt, static_cast<std::int64_t>(e.byte)},
                     fmt::format("a JSON camera file ({})", e.what()));
  }
  if (!doc.is_object()) throw ParseError(name, {}, "a JSON object with the camera's keys");
  Camera c;
  c.width = read_size(doc, name, "width");
  c.height = read_size(doc, name, "height");
  const auto k = read_numbers(doc, name, "K", 9, 3);
  const auto r = read_numbers(doc, name, "R", 9, 3);
  const auto d = read_numbers(doc, name, "dist", 5, 5);
  const auto t = read_numbers(doc, name, "t", 3, 3);
  c.K = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(k.data());
  c.R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.data());
  c.dist = Eigen::Map<const Eigen::Matrix<double, 5, 1>>(d.data());
  c.t = Eigen::Map<const Eigen::Vector3d>(t.data());
  // A bad camera in a file is a bad file: same problems as validate(), reported as a parse error.
  const auto problems = camera_problems(c);
  if (!problems.empty()) throw ParseError(name, {}, "a valid camera: " + join(problems));
  return c;
}

void write_camera(const std::filesystem::path& path, const Camera& camera) {
  validate(camera, path.string());
  auto row_major = [](const Eigen::Matrix3d& m) {
    std::vector<double> v;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) v.push_back(m(i, j));
    return v;
  };
  nlohmann::json doc;
  doc["width"] = camera.width;
  doc["height"] = camera.height;
  doc["K"] = row_major(camera.K);
  doc["dist"] = std::vector<double>(camera.dist.data(), camera.dist.data() + 5);
  doc["R"] = row_major(camera.R);
  doc["t"] = std::vector<double>(camera.t.data(), camera.t.data() + 3);
  write_file_atomically(path, [&](std::ostream& out) { out << doc.dump(2) << '\n'; });
}

}  // namespace duet
