// Line plots drawn by PLplot (thesis §6.6 and §7.5; see plot.hpp). PLplot is a
// C library with process-wide state — a current stream, error handlers, a device table — so
// every plot takes one lock, draws on a stream of its own and ends that stream before unlocking.
#include "plot.hpp"

#include <fmt/format.h>
#include <plplot.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"

namespace duet::cli {
namespace {

constexpr PLINT kWidthPx = 1000, kHeightPx = 560;

// cmap0 indices: 0 background, 1 axes and text, 2… series (matplotlib's tab10, which stays
// distinguishable in grey print), kGrid the grid lines.
struct Rgb {
  PLINT r, g, b;
};
constexpr Rgb kSeriesColours[] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
                                  {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127},
                                  {188, 189, 34},  {23, 190, 207}};
constexpr PLINT kFirstSeriesColour = 2;
constexpr PLINT kSeriesColourCount = static_cast<PLINT>(std::size(kSeriesColours));
constexpr PLINT kGrid = kFirstSeriesColour + kSeriesColourCount;

std::mutex& plplot_mutex() {
  static std::mutex mutex;
  return mutex;
}

// plabort means PLplot skipped a call, so the picture is incomplete: the messages are collected
// (under plplot_mutex) and turned into an IoError once the stream is closed, instead of PLplot's
// default of printing them.
std::string& abort_messages() {
  static std::string messages;
  return messages;
}
void on_plplot_abort(PLCHAR_VECTOR message) {
  std::string& all = abort_messages();
  if (!all.empty()) all += "; ";
  all += message != nullptr ? message : "(no message)";
}

// plexit would print to stderr and call exit(): a plot must never end the program, so the
// handler throws instead (libplplot has unwind tables, so the exception passes through it).
struct PlplotFatal : std::runtime_error {
  using std::runtime_error::runtime_error;
};
int on_plplot_exit(PLCHAR_VECTOR message) {
  throw PlplotFatal(message != nullptr ? message : "(no message)");
}

bool has_device(const std::string& name) {
  // plgDevs fills caller-owned arrays of at most `count` entries.
  std::vector<PLCHAR_VECTOR> menus(128), names(128);
  PLCHAR_VECTOR* menu_data = menus.data();
  PLCHAR_VECTOR* name_data = names.data();
  int count = static_cast<int>(names.size());
  plgDevs(&menu_data, &name_data, &count);
  for (int i = 0; i < count; ++i) {
    if (name_data[i] != nullptr && name == name_data[i]) return true;
  }
  return false;
}

std::string device_for(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::vector<std::string> candidates;
  if (extension == ".png") {
    candidates = {"pngcairo"};
  } else if (extension == ".svg") {
    candidates = {"svgcairo", "svg"};
  } else {
    throw InvalidArgument(
        fmt::format("{}: a plot is written as .png or .svg, not '{}'", path.string(), extension));
  }
  for (const std::string& device : candidates) {
    if (has_device(device)) return device;
  }
  throw IoError(fmt::format("{}: PLplot has no {} device (Debian package plplot-driver-cairo)",
                            path.string(), candidates.front()));
}

// '#' starts a PLplot text escape (#u superscript, #(nnn) a glyph); a label's own '#' is doubled.
std::string plplot_text(const std::string& text) {
  std::string escaped;
  for (const char c : text) {
    escaped += c;
    if (c == '#') escaped += '#';
  }
  return escaped;
}

// Makes a fresh PLplot stream current and, whatever happens, ends it and restores the stream
// that was current before — unless PLplot failed fatally, when its state cannot be trusted
// any more and the stream is abandoned rather than touched again.
class PlplotStream {
 public:
  PlplotStream() {
    plgstrm(&previous_);
    plmkstrm(&stream_);
    if (stream_ < 0) throw std::runtime_error("no free PLplot stream");
  }
  ~PlplotStream() {
    if (!abandoned_) end();
  }
  PlplotStream(const PlplotStream&) = delete;
  PlplotStream& operator=(const PlplotStream&) = delete;
  void end() {
    if (ended_) return;
    ended_ = true;
    if (initialised_) {
      plsstrm(stream_);
      plend1();  // writes the page (pngcairo writes the PNG here) and closes the file
    }
    plsstrm(previous_);
  }
  void initialised() { initialised_ = true; }
  void abandon() { abandoned_ = true; }

 private:
  PLINT previous_ = 0;
  PLINT stream_ = -1;
  bool initialised_ = false;
  bool ended_ = false;
  bool abandoned_ = false;
};

void draw(const std::string& device, const std::filesystem::path& file, const std::string& title,
          const std::string& x_label, const std::string& y_label,
          const std::vector<PlotSeries>& series, PlplotStream& stream) {
  plsdev(device.c_str());
  plsfnam(file.string().c_str());
  plspage(0.0, 0.0, kWidthPx, kHeightPx, 0, 0);
  plscmap0n(kGrid + 1);
  plscol0(0, 255, 255, 255);
  plscol0(1, 0, 0, 0);
  for (PLINT k = 0; k < kSeriesColourCount; ++k) {
    plscol0(kFirstSeriesColour + k, kSeriesColours[k].r, kSeriesColours[k].g, kSeriesColours[k].b);
  }
  plscol0(kGrid, 225, 225, 225);
  plinit();
  stream.initialised();

  Eigen::Index longest = 0;
  std::size_t longest_label = 0;
  for (const PlotSeries& s : series) {
    longest = std::max(longest, s.values.size());
    longest_label = std::max(longest_label, s.label.size());
  }
  const double x_max = std::max<double>(1.0, static_cast<double>(longest - 1));
  const PlotRange range = plot_value_range(series);
  // A margin of 3 % keeps a line at the extreme value clear of the frame.
  // (Scaled before subtracting, so ±1e308 cannot overflow.)
  const double margin = 0.03 * range.max - 0.03 * range.min;

  pladv(0);
  plschr(0.0, 0.9);
  // The legend sits in a column of its own right of the plot area, its width following the
  // longest label (about 0.0095 of the page width per character at the legend's text size,
  // plus the line sample and padding), so it never covers data and never leaves the page.
  const double legend_width =
      series.empty() ? 0.0 : std::min(0.45, 0.10 + 0.0095 * static_cast<double>(longest_label));
  const double plot_right = 0.975 - legend_width;
  // Left: room for the rotated y tick labels and the y label; top: the title alone.
  constexpr double kPlotLeft = 0.085, kPlotBottom = 0.12, kPlotTop = 0.91;
  plvpor(kPlotLeft, plot_right, kPlotBottom, kPlotTop);
  plwind(0.0, x_max, range.min - margin, range.max + margin);
  plwidth(1.0);
  plcol0(kGrid);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  plcol0(1);
  plbox("bcnst", 0.0, 0, "bcnst", 0.0, 0);
  pllab(plplot_text(x_label).c_str(), plplot_text(y_label).c_str(), plplot_text(title).c_str());

  plwidth(2.0);
  std::vector<PLFLT> xs, ys;
  for (std::size_t k = 0; k < series.size(); ++k) {
    plcol0(kFirstSeriesColour + static_cast<PLINT>(k) % kSeriesColourCount);
    const Eigen::VectorXd& v = series[k].values;
    // Each run of finite values is one polyline; a run of one point is drawn as a dot.
    for (Eigen::Index begin = 0; begin < v.size();) {
      if (!std::isfinite(v[begin])) {
        ++begin;
        continue;
      }
      Eigen::Index end = begin;
      while (end < v.size() && std::isfinite(v[end])) ++end;
      xs.clear();
      ys.clear();
      for (Eigen::Index i = begin; i < end; ++i) {
        xs.push_back(static_cast<PLFLT>(i));
        ys.push_back(v[i]);
      }
      if (xs.size() == 1) {
        plpoin(1, xs.data(), ys.data(), 17);
      } else {
        plline(static_cast<PLINT>(xs.size()), xs.data(), ys.data());
      }
      begin = end;
    }
  }

  if (!series.empty()) {
    const auto n = static_cast<PLINT>(series.size());
    std::vector<PLINT> options(series.size(), PL_LEGEND_LINE), text_colours(series.size(), 1),
        line_colours, line_styles(series.size(), 1);
    std::vector<PLFLT> line_widths(series.size(), 2.0);
    std::vector<std::string> labels;
    std::vector<PLCHAR_VECTOR> texts;
    for (PLINT k = 0; k < n; ++k) {
      line_colours.push_back(kFirstSeriesColour + k % kSeriesColourCount);
      labels.push_back(plplot_text(series[static_cast<std::size_t>(k)].label));
    }
    for (const std::string& label : labels) texts.push_back(label.c_str());
    // pllegend places relative to the current viewport: the legend column, top left.
    const double legend_left = plot_right + 0.015;
    plvpor(legend_left, 0.995, kPlotBottom, kPlotTop);
    plwind(0.0, 1.0, 0.0, 1.0);
    PLFLT legend_w = 0.0, legend_h = 0.0;
    plwidth(1.0);
    pllegend(&legend_w, &legend_h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
             PL_POSITION_INSIDE | PL_POSITION_TOP | PL_POSITION_LEFT | PL_POSITION_VIEWPORT, 0.0,
             0.0, 0.05 / (0.995 - legend_left), 0, 1, 1, 0, 0, n, options.data(), 1.0, 0.85, 2.0,
             0.0, text_colours.data(), texts.data(), nullptr, nullptr, nullptr, nullptr,
             line_colours.data(), line_styles.data(), line_widths.data(), nullptr, nullptr, nullptr,
             nullptr);
  }
  stream.end();
}

}  // namespace

PlotRange plot_value_range(const std::vector<PlotSeries>& series) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  for (const PlotSeries& s : series) {
    for (const double v : s.values) {
      if (!std::isfinite(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (!(lo <= hi)) return {0.0, 1.0};
  // A span below ~1e-12 of the magnitude is rounding noise: PLplot cannot label it, and the
  // reader is better served by seeing the value as constant.
  if (hi - lo <= 1e-12 * std::max(std::abs(lo), std::abs(hi))) {
    const double centre = 0.5 * (lo + hi);
    const double half = centre == 0.0 ? 1.0 : 0.05 * std::abs(centre);
    return {centre - half, centre + half};
  }
  return {lo, hi};
}

void write_line_plot_png(const std::filesystem::path& path, const std::string& title,
                         const std::string& x_label, const std::string& y_label,
                         const std::vector<PlotSeries>& series) {
  const std::lock_guard<std::mutex> lock(plplot_mutex());
  const std::string device = device_for(path);
  AtomicOutputPath out(path);
  // PLplot retries a file it cannot open ten times and then exits: find out first, here.
  {
    std::FILE* probe = std::fopen(out.temporary().string().c_str(), "wb");
    if (probe == nullptr) {
      throw IoError(
          fmt::format("{}: cannot write the plot: {}", path.string(), std::strerror(errno)));
    }
    std::fclose(probe);
  }

  // The handlers are process-wide: installed for this plot only, PLplot's defaults after.
  struct Handlers {
    Handlers() {
      plsabort(on_plplot_abort);
      plsexit(on_plplot_exit);
      abort_messages().clear();
    }
    ~Handlers() {
      plsabort(nullptr);
      plsexit(nullptr);
    }
  } handlers;
  try {
    PlplotStream stream;
    try {
      draw(device, out.temporary(), title, x_label, y_label, series, stream);
    } catch (const PlplotFatal&) {
      stream.abandon();
      throw;
    }
  } catch (const std::runtime_error& e) {
    throw IoError(fmt::format("{}: PLplot could not draw the plot: {}", path.string(), e.what()));
  }
  if (!abort_messages().empty()) {
    throw IoError(
        fmt::format("{}: PLplot could not draw the plot: {}", path.string(), abort_messages()));
  }
  std::error_code ec;
  const auto size = std::filesystem::file_size(out.temporary(), ec);
  if (ec || size == 0) {
    throw IoError(fmt::format("{}: PLplot wrote no {} output", path.string(), device));
  }
  out.commit();
}

}  // namespace duet::cli
