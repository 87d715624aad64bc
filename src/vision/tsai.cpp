// Import of Tsai calibrations (PETS 2009 XML layout) into duet's OpenCV-model camera
// (docs/vision.md §Camera).
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "duet/io/error.hpp"
#include "duet/vision/camera.hpp"

namespace duet {
namespace {

struct XmlElement {
  std::int64_t line = 0;
  std::map<std::string, std::string> attributes;
};

// The PETS files are three flat elements with attributes; a full XML parser is not needed, but
// every missing element or attribute is reported with the file and line.
XmlElement find_element(const std::string& text, const std::string& path, const std::string& tag) {
  const std::regex element("<" + tag + "\\b([^>]*)>");
  std::smatch match;
  if (!std::regex_search(text, match, element)) {
    throw ParseError(path, {}, fmt::format("a <{}> element (Tsai calibration)", tag));
  }
  XmlElement out;
  out.line = 1 + std::count(text.begin(), text.begin() + match.position(0), '\n');
  const std::string body = match[1].str();
  const std::regex attribute("([A-Za-z_][A-Za-z0-9_]*)\\s*=\\s*\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(body.begin(), body.end(), attribute);
       it != std::sregex_iterator(); ++it) {
    out.attributes[(*it)[1].str()] = (*it)[2].str();
  }
  return out;
}

double number(const XmlElement& e, const std::string& path, const std::string& tag,
              const std::string& name) {
  const auto it = e.attributes.find(name);
  const FileLocation where{e.line, std::nullopt};
  if (it == e.attributes.end()) {
    throw ParseError(path, where, fmt::format("attribute {}=\"…\" on <{}>", name, tag));
  }
  std::istringstream in(it->second);
  double value = 0.0;
  in >> value;
  if (in.fail() || !in.eof() || !std::isfinite(value)) {
    throw ParseError(path, where,
                     fmt::format("a finite number in {}=\"{}\" on <{}>", name, it->second, tag));
  }
  return value;
}

Eigen::Matrix3d tsai_rotation(double rx, double ry, double rz) {
  // Willson's cal_main.c builds r1..r9 as exactly this product.
  return (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace

TsaiCalibration read_tsai_calibration(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path);
  if (!in) throw IoError(fmt::format("{}: cannot open Tsai calibration file", name));
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  const auto geometry = find_element(text, name, "Geometry");
  const auto intrinsic = find_element(text, name, "Intrinsic");
  const auto extrinsic = find_element(text, name, "Extrinsic");
  TsaiCalibration t;
  t.width = static_cast<int>(number(geometry, name, "Geometry", "width"));
  t.height = static_cast<int>(number(geometry, name, "Geometry", "height"));
  t.dpx_mm = number(geometry, name, "Geometry", "dpx");
  t.dpy_mm = number(geometry, name, "Geometry", "dpy");
  t.focal_mm = number(intrinsic, name, "Intrinsic", "focal");
  t.kappa1_per_mm2 = number(intrinsic, name, "Intrinsic", "kappa1");
  t.cx_px = number(intrinsic, name, "Intrinsic", "cx");
  t.cy_px = number(intrinsic, name, "Intrinsic", "cy");
  t.sx = number(intrinsic, name, "Intrinsic", "sx");
  t.tx_mm = number(extrinsic, name, "Extrinsic", "tx");
  t.ty_mm = number(extrinsic, name, "Extrinsic", "ty");
  t.tz_mm = number(extrinsic, name, "Extrinsic", "tz");
  t.rx = number(extrinsic, name, "Extrinsic", "rx");
  t.ry = number(extrinsic, name, "Extrinsic", "ry");
  t.rz = number(extrinsic, name, "Extrinsic", "rz");
  std::vector<std::string> problems;
  if (t.width <= 0 || t.height <= 0) problems.push_back("image size must be positive");
  if (!(t.focal_mm > 0) || !(t.dpx_mm > 0) || !(t.dpy_mm > 0) || !(t.sx > 0)) {
    problems.push_back("focal, dpx, dpy and sx must be positive");
  }
  if (!problems.empty()) {
    std::string all;
    for (const auto& p : problems) all += (all.empty() ? "" : "; ") + p;
    throw ParseError(name, {}, "a valid Tsai calibration: " + all);
  }
  return t;
}

Eigen::Matrix3d duet_from_tsai_world() {
  Eigen::Matrix3d m;
  m << 1, 0, 0,  //
      0, 0, 1,   //
      0, -1, 0;
  return m;
}

Camera camera_from_tsai(const TsaiCalibration& tsai, double* fit_rms_px) {
  Camera c;
  c.width = tsai.width;
  c.height = tsai.height;
  const double fx = tsai.sx * tsai.focal_mm / tsai.dpx_mm;
  const double fy = tsai.focal_mm / tsai.dpy_mm;
  c.K << fx, 0, tsai.cx_px, 0, fy, tsai.cy_px, 0, 0, 1;
  // x_c = R_t · x_pets + T and x_pets = Mᵀ · x_duet, so R = R_t · Mᵀ.
  c.R = tsai_rotation(tsai.rx, tsai.ry, tsai.rz) * duet_from_tsai_world().transpose();
  c.t = Eigen::Vector3d(tsai.tx_mm, tsai.ty_mm, tsai.tz_mm);

  // Tsai maps distorted → undistorted; OpenCV undistorted → distorted. Sample distorted pixels
  // over the whole image, map them through Tsai to undistorted normalised coordinates, and fit
  // x_d = x_u (1 + k1 r² + k2 r⁴ + k3 r⁶) by linear least squares, residuals weighted by the
  // focal lengths so the fit minimises pixel error. The 8-px grid is far denser than needed to
  // pin three coefficients.
  const int step = 8;
  std::vector<Eigen::Vector2d> distorted, undistorted;
  for (int v = 0; v <= tsai.height; v += step) {
    for (int u = 0; u <= tsai.width; u += step) {
      const double xd_mm = (u - tsai.cx_px) * tsai.dpx_mm / tsai.sx;
      const double yd_mm = (v - tsai.cy_px) * tsai.dpy_mm;
      const double scale = 1.0 + tsai.kappa1_per_mm2 * (xd_mm * xd_mm + yd_mm * yd_mm);
      distorted.emplace_back(xd_mm / tsai.focal_mm, yd_mm / tsai.focal_mm);
      undistorted.emplace_back(xd_mm * scale / tsai.focal_mm, yd_mm * scale / tsai.focal_mm);
    }
  }
  const Eigen::Index n = static_cast<Eigen::Index>(distorted.size());
  Eigen::MatrixXd a(2 * n, 3);
  Eigen::VectorXd b(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d& xu = undistorted[i];
    const double r2 = xu.squaredNorm();
    const Eigen::Vector3d powers(r2, r2 * r2, r2 * r2 * r2);
    a.row(2 * i) = fx * xu.x() * powers.transpose();
    a.row(2 * i + 1) = fy * xu.y() * powers.transpose();
    b(2 * i) = fx * (distorted[i].x() - xu.x());
    b(2 * i + 1) = fy * (distorted[i].y() - xu.y());
  }
  const Eigen::Vector3d k = a.colPivHouseholderQr().solve(b);
  c.dist << k(0), k(1), 0.0, 0.0, k(2);
  if (fit_rms_px) *fit_rms_px = std::sqrt((a * k - b).squaredNorm() / static_cast<double>(n));
  return c;
}

Camera import_tsai_camera(const std::filesystem::path& path) {
  const Camera c = camera_from_tsai(read_tsai_calibration(path));
  validate(c, path.string());
  return c;
}

}  // namespace duet
