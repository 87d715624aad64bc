// The PLplot line plotter behind every `--plot` (src/cli/plot.hpp; thesis §6.6 and
// §7.5): the y range is the finite data's (negative values too), NaN/inf are gaps, PNG and
// SVG by extension, written atomically, errors name the file, nothing goes to standard output.
#include "plot.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "duet/io/error.hpp"
#include "test_support.hpp"

namespace duet::cli {
namespace {

using test::read_text;
using test::TempDir;

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

Eigen::VectorXd values(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (const double x : v) out[i++] = x;
  return out;
}

std::vector<std::string> entries_of(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// ---- the y range, by hand --------------------------------------------------------------------

TEST(PlotValueRange, IsTheFiniteMinAndMaxOverEverySeries) {
  const PlotRange r =
      plot_value_range({{"a", values({1.0, -3.0, kNaN, 2.0})}, {"b", values({kInf, 0.5, -kInf})}});
  EXPECT_EQ(r.min, -3.0);
  EXPECT_EQ(r.max, 2.0);
}

TEST(PlotValueRange, AllNegativeLogLikelihoods) {
  const PlotRange r = plot_value_range({{"ll", values({-1e10, -250.0, -3e4})}});
  EXPECT_EQ(r.min, -1e10);
  EXPECT_EQ(r.max, -250.0);
}

TEST(PlotValueRange, ConstantSeriesGetsSymmetricFivePercent) {
  PlotRange r = plot_value_range({{"c", values({4.0, 4.0, 4.0})}});
  EXPECT_DOUBLE_EQ(r.min, 3.8);
  EXPECT_DOUBLE_EQ(r.max, 4.2);
  r = plot_value_range({{"c", values({-200.0, kNaN, -200.0})}});
  EXPECT_DOUBLE_EQ(r.min, -210.0);
  EXPECT_DOUBLE_EQ(r.max, -190.0);
  r = plot_value_range({{"zero", values({0.0, 0.0})}});
  EXPECT_EQ(r.min, -1.0);
  EXPECT_EQ(r.max, 1.0);
}

TEST(PlotValueRange, NoFiniteValueGivesZeroToOne) {
  for (const auto& series : std::vector<std::vector<PlotSeries>>{
           {}, {{"empty", Eigen::VectorXd()}}, {{"gaps", values({kNaN, kInf, -kInf})}}}) {
    const PlotRange r = plot_value_range(series);
    EXPECT_EQ(r.min, 0.0);
    EXPECT_EQ(r.max, 1.0);
  }
}

// ---- the pictures ----------------------------------------------------------------------------

// The series' colours as the plotter assigns them (plot.cpp: tab10, in order), in BGR.
const cv::Vec3b kFirstColour(180, 119, 31);
const cv::Vec3b kSecondColour(14, 127, 255);

bool near(const cv::Vec3b& a, const cv::Vec3b& b) {
  // Anti-aliased edges blend with white; the line's core keeps the colour within a few levels.
  return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) <= 24;
}

// Dark enough to be the frame (a 1-pixel line anti-aliased over two columns is mid-grey), not
// the light grey grid.
bool dark(const cv::Vec3b& p) { return p[0] < 170 && p[1] < 170 && p[2] < 170; }

// The plot frame's left and right columns: the only columns with a long run of dark pixels
// (the legend's box is far shorter than the plot area).
std::pair<int, int> frame_columns(const cv::Mat& image) {
  int left = image.cols, right = -1;
  for (int c = 0; c < image.cols; ++c) {
    int count = 0;
    for (int r = 0; r < image.rows; ++r) {
      if (dark(image.at<cv::Vec3b>(r, c))) ++count;
    }
    if (count > image.rows / 2) {
      left = std::min(left, c);
      right = std::max(right, c);
    }
  }
  return {left, right};
}

struct ColourPixels {
  int count = 0;
  int min_row = 1 << 30, max_row = -1;
};
ColourPixels colour_in_columns(const cv::Mat& image, const cv::Vec3b& colour, int c0, int c1) {
  ColourPixels out;
  for (int r = 0; r < image.rows; ++r) {
    for (int c = std::max(0, c0); c <= std::min(image.cols - 1, c1); ++c) {
      if (!near(image.at<cv::Vec3b>(r, c), colour)) continue;
      ++out.count;
      out.min_row = std::min(out.min_row, r);
      out.max_row = std::max(out.max_row, r);
    }
  }
  return out;
}

TEST(LinePlot, PngHasItsSizeAndIsNotBlank) {
  TempDir dir;
  Eigen::VectorXd a(200), b(200);
  for (Eigen::Index i = 0; i < 200; ++i) {
    a[i] = 100.0 + 50.0 * std::sin(0.05 * static_cast<double>(i));
    b[i] = 80.0 + 0.2 * static_cast<double>(i);
  }
  write_line_plot_png(dir / "p.png", "error of generated B", "frame", "error (mm)",
                      {{"standard", a}, {"windowed", b}});
  const cv::Mat image = cv::imread((dir / "p.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 1000);
  EXPECT_EQ(image.rows, 560);
  const auto [left, right] = frame_columns(image);
  ASSERT_LT(left, right);
  EXPECT_GT(right - left, 500);  // the plot area takes most of the width
  // Both lines are drawn inside the frame, and each colour is in the legend right of it.
  EXPECT_GT(colour_in_columns(image, kFirstColour, left + 2, right - 2).count, 300);
  EXPECT_GT(colour_in_columns(image, kSecondColour, left + 2, right - 2).count, 300);
  EXPECT_GT(colour_in_columns(image, kFirstColour, right + 2, image.cols - 1).count, 10);
  EXPECT_GT(colour_in_columns(image, kSecondColour, right + 2, image.cols - 1).count, 10);
  EXPECT_EQ(entries_of(dir.path()), std::vector<std::string>{"p.png"});
}

TEST(LinePlot, NegativeDataFillsThePlotHeight) {
  // y = −100 … +100 in a straight line: if the range assumed y ≥ 0 (the old plotter), half the
  // line would be clipped away or the plot would never finish.
  TempDir dir;
  Eigen::VectorXd y(101);
  for (Eigen::Index i = 0; i < 101; ++i) y[i] = -100.0 + 2.0 * static_cast<double>(i);
  write_line_plot_png(dir / "neg.png", "log-likelihood", "frame", "LL", {{"ll", y}});
  const cv::Mat image = cv::imread((dir / "neg.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  const auto [left, right] = frame_columns(image);
  const ColourPixels line = colour_in_columns(image, kFirstColour, left + 2, right - 2);
  ASSERT_GT(line.count, 300);
  // The window is the data's range plus a margin of 3 % of it each side, so the data span is
  // 200/212 of the frame's height. Frame height: rows with the frame's dark top and bottom lines.
  int top = image.rows, bottom = -1;
  for (int r = 0; r < image.rows; ++r) {
    int count = 0;
    for (int c = left; c <= right; ++c) {
      if (dark(image.at<cv::Vec3b>(r, c))) ++count;
    }
    if (count > (right - left) / 2) {
      top = std::min(top, r);
      bottom = std::max(bottom, r);
    }
  }
  ASSERT_LT(top, bottom);
  const double expected = (bottom - top) * 200.0 / 212.0;
  // ± 6 pixels: the 2-pixel line width and anti-aliasing at both ends.
  EXPECT_NEAR(line.max_row - line.min_row, expected, 6.0);
  // Rising data: the line's left end is low (large row), its right end high.
  const ColourPixels first = colour_in_columns(image, kFirstColour, left + 2, left + 12);
  const ColourPixels last = colour_in_columns(image, kFirstColour, right - 12, right - 2);
  ASSERT_GT(first.count, 0);
  ASSERT_GT(last.count, 0);
  EXPECT_GT(first.min_row, last.max_row + 300);
}

TEST(LinePlot, NanIsAGapAndAnAllNanSeriesIsOnlyInTheLegend) {
  TempDir dir;
  Eigen::VectorXd y = Eigen::VectorXd::Constant(100, -5.0);
  for (Eigen::Index i = 0; i < 100; ++i) y[i] = -5.0 - 0.01 * static_cast<double>(i);
  y.segment(40, 20).setConstant(kNaN);
  y[70] = kInf;
  const Eigen::VectorXd missing = Eigen::VectorXd::Constant(100, kNaN);
  write_line_plot_png(dir / "gaps.png", "gaps", "frame", "y", {{"y", y}, {"missing", missing}});
  const cv::Mat image = cv::imread((dir / "gaps.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  const auto [left, right] = frame_columns(image);
  ASSERT_LT(left, right);
  // x = 0 … 99 maps linearly onto the frame.
  auto column = [&, l = left, r = right](double x) {
    return l + static_cast<int>(std::lround((r - l) * x / 99.0));
  };
  EXPECT_GT(colour_in_columns(image, kFirstColour, column(10), column(30)).count, 50);
  EXPECT_EQ(colour_in_columns(image, kFirstColour, column(41), column(58)).count, 0);
  EXPECT_GT(colour_in_columns(image, kFirstColour, column(61), column(68)).count, 10);
  EXPECT_EQ(colour_in_columns(image, kFirstColour, column(69.4), column(70.6)).count, 0);
  EXPECT_EQ(colour_in_columns(image, kSecondColour, left + 2, right - 2).count, 0);
  EXPECT_GT(colour_in_columns(image, kSecondColour, right + 2, image.cols - 1).count, 10);
}

TEST(LinePlot, EdgeCasesStillGiveAPicture) {
  TempDir dir;
  const std::vector<std::vector<PlotSeries>> cases = {
      {},
      {{"constant", Eigen::VectorXd::Constant(50, 3.0)}},
      {{"one point", values({7.0})}},
      {{"isolated", values({kNaN, 1.0, kNaN, 2.0, kNaN})}},
      {{"all NaN", Eigen::VectorXd::Constant(10, kNaN)}},
      {{"huge", values({-1e12, -1e10, 5e3})}}};
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const auto file = dir / ("case" + std::to_string(k) + ".png");
    write_line_plot_png(file, "trial #3 ## edge", "frame", "y", cases[k]);
    const cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << "case " << k;
    EXPECT_EQ(image.cols, 1000);
    EXPECT_EQ(image.rows, 560);
    cv::Mat grey;
    cv::extractChannel(image, grey, 1);
    EXPECT_LT(cv::countNonZero(grey > 250), image.rows * image.cols) << "case " << k;
  }
}

TEST(LinePlot, SvgByExtension) {
  TempDir dir;
  write_line_plot_png(dir / "p.svg", "svg", "frame", "mm",
                      {{"a", values({1.0, -2.0, 3.0})}, {"b", values({kNaN, 0.0, 1.0})}});
  const std::string text = read_text(dir / "p.svg");
  const bool xml_start = text.rfind("<?xml", 0) == 0 || text.rfind("<svg", 0) == 0;
  EXPECT_TRUE(xml_start) << text.substr(0, 80);
  EXPECT_NE(text.find("</svg>"), std::string::npos);
  EXPECT_EQ(entries_of(dir.path()), std::vector<std::string>{"p.svg"});
}

TEST(LinePlot, NothingOnStandardOutput) {
  TempDir dir;
  testing::internal::CaptureStdout();
  write_line_plot_png(dir / "quiet.png", "quiet", "frame", "y", {{"a", values({1.0, 2.0})}});
  write_line_plot_png(dir / "quiet.svg", "quiet", "frame", "y", {{"a", values({1.0, 2.0})}});
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
}

TEST(LinePlot, UnwritablePathNamesTheFileAndLeavesNothing) {
  TempDir dir;
  const auto missing_dir = dir / "no_such_folder" / "p.png";
  try {
    write_line_plot_png(missing_dir, "t", "x", "y", {{"a", values({1.0, 2.0})}});
    ADD_FAILURE() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(missing_dir.string()), std::string::npos) << e.what();
  }
  EXPECT_TRUE(entries_of(dir.path()).empty());

  // The target is a non-empty folder: drawing works, the final rename cannot.
  std::filesystem::create_directories(dir / "taken.png");
  test::write_text(dir / "taken.png" / "keep.txt", "x");
  try {
    write_line_plot_png(dir / "taken.png", "t", "x", "y", {{"a", values({1.0, 2.0})}});
    ADD_FAILURE() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "taken.png").string()), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(entries_of(dir.path()), std::vector<std::string>{"taken.png"});
  EXPECT_EQ(entries_of(dir / "taken.png"), std::vector<std::string>{"keep.txt"});
}

TEST(LinePlot, OtherExtensionIsRefused) {
  TempDir dir;
  EXPECT_THROW(write_line_plot_png(dir / "p.jpg", "t", "x", "y", {{"a", values({1.0})}}),
               InvalidArgument);
  EXPECT_TRUE(entries_of(dir.path()).empty());
}

TEST(LinePlot, ConcurrentPlotsDoNotCollide) {
  TempDir dir;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&dir, t] {
      Eigen::VectorXd y(64);
      for (Eigen::Index i = 0; i < 64; ++i) y[i] = t * 10.0 - static_cast<double>(i);
      write_line_plot_png(dir / ("t" + std::to_string(t) + (t % 2 ? ".svg" : ".png")), "t", "x",
                          "y", {{"a", y}});
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; t += 2) {
    const cv::Mat image = cv::imread((dir / ("t" + std::to_string(t) + ".png")).string());
    ASSERT_FALSE(image.empty());
    EXPECT_EQ(image.cols, 1000);
  }
  for (int t = 1; t < 4; t += 2) {
    EXPECT_NE(read_text(dir / ("t" + std::to_string(t) + ".svg")).find("</svg>"),
              std::string::npos);
  }
  EXPECT_EQ(entries_of(dir.path()).size(), 4u);
}

}  // namespace
}  // namespace duet::cli
