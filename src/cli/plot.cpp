#include "plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"

namespace duet::cli {
namespace {

// A "nice" tick step (1, 2 or 5 × 10^k) giving about `ticks` intervals over `span`.
double tick_step(double span, int ticks) {
  const double raw = span / ticks;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * magnitude >= raw) return m * magnitude;
  }
  return 10.0 * magnitude;
}

const cv::Scalar kColours[] = {{200, 80, 30}, {40, 40, 220},   {40, 160, 40}, {160, 40, 160},
                               {0, 150, 220}, {120, 120, 120}, {0, 0, 0},     {200, 200, 0}};

}  // namespace

void write_line_plot_png(const std::filesystem::path& path, const std::string& title,
                         const std::string& x_label, const std::string& y_label,
                         const std::vector<PlotSeries>& series) {
  const int width = 1000, height = 560, left = 80, right = 190, top = 40, bottom = 60;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  Eigen::Index x_max = 1;
  double y_max = 1e-9;
  for (const auto& s : series) {
    x_max = std::max<Eigen::Index>(x_max, s.values.size() - 1);
    if (s.values.size() > 0) y_max = std::max(y_max, s.values.maxCoeff());
  }
  const double y_step = tick_step(y_max, 6);
  y_max = std::ceil(y_max / y_step) * y_step;
  const int plot_w = width - left - right, plot_h = height - top - bottom;
  auto to_pixel = [&](double x, double y) {
    return cv::Point(left + static_cast<int>(std::lround(x / static_cast<double>(x_max) * plot_w)),
                     top + plot_h - static_cast<int>(std::lround(y / y_max * plot_h)));
  };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar black(0, 0, 0), grey(220, 220, 220);
  for (double y = 0.0; y <= y_max + 1e-9; y += y_step) {
    cv::line(image, to_pixel(0, y), to_pixel(static_cast<double>(x_max), y), grey, 1);
    cv::putText(image, fmt::format("{:g}", y), to_pixel(0, y) + cv::Point(-60, 5), font, 0.45,
                black, 1, cv::LINE_AA);
  }
  const double x_step = tick_step(static_cast<double>(x_max), 8);
  for (double x = 0.0; x <= static_cast<double>(x_max) + 1e-9; x += x_step) {
    cv::line(image, to_pixel(x, 0), to_pixel(x, 0) + cv::Point(0, 5), black, 1);
    cv::putText(image, fmt::format("{:g}", x), to_pixel(x, 0) + cv::Point(-10, 22), font, 0.45,
                black, 1, cv::LINE_AA);
  }
  cv::rectangle(image, cv::Point(left, top), cv::Point(left + plot_w, top + plot_h), black, 1);
  for (std::size_t k = 0; k < series.size(); ++k) {
    const cv::Scalar colour = kColours[k % std::size(kColours)];
    const auto& v = series[k].values;
    for (Eigen::Index i = 1; i < v.size(); ++i) {
      cv::line(image, to_pixel(static_cast<double>(i - 1), v[i - 1]),
               to_pixel(static_cast<double>(i), v[i]), colour, 2, cv::LINE_AA);
    }
    const cv::Point legend(left + plot_w + 15, top + 20 + 24 * static_cast<int>(k));
    cv::line(image, legend, legend + cv::Point(25, 0), colour, 3);
    cv::putText(image, series[k].label, legend + cv::Point(32, 5), font, 0.45, black, 1,
                cv::LINE_AA);
  }
  cv::putText(image, title, cv::Point(left, 25), font, 0.6, black, 1, cv::LINE_AA);
  cv::putText(image, x_label, cv::Point(left + plot_w / 2 - 30, height - 15), font, 0.5, black, 1,
              cv::LINE_AA);
  cv::putText(image, y_label, cv::Point(5, top - 10), font, 0.5, black, 1, cv::LINE_AA);

  AtomicOutputPath out(path);
  if (!cv::imwrite(out.temporary().string(), image)) {
    throw IoError(fmt::format("{}: could not write the PNG plot", path.string()));
  }
  out.commit();
}

}  // namespace duet::cli
