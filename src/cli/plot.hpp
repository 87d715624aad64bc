// Line plots for the evaluation commands (thesis §6.6: error per frame of each decoder,
// Figs. 6.11–6.19; thesis §7.5 and the split curves), drawn by PLplot as PNG
// (pngcairo) or SVG (svgcairo, else PLplot's own svg device), chosen by the file's extension.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace duet::cli {

struct PlotSeries {
  std::string label;
  Eigen::VectorXd values;  ///< y per x = 0, 1, 2, …; NaN and ±inf are gaps in the line
};

/// The y interval a plot covers before its margin: [min, max] of every finite value of every
/// series (negative values included). A constant y = v gives [v − h, v + h] with h = 0.05·|v|
/// (h = 1 for v = 0); no finite value at all gives [0, 1].
struct PlotRange {
  double min = 0.0;
  double max = 1.0;
};
PlotRange plot_value_range(const std::vector<PlotSeries>& series);

/// Writes a plot of every series against its index (y over plot_value_range plus 3 % of it each
/// side), with title, axis labels and a legend beside the plot area, to `path` atomically: `.png`
/// (1000 × 560 pixels) or `.svg`, by extension (any other extension is an InvalidArgument).
/// Non-finite values are gaps; a series with no finite value appears only in the legend. Throws
/// IoError naming `path` when PLplot cannot write it; nothing is left at `path` then. Safe to call
/// from several threads (PLplot's global state is used under one lock, on a stream of its own).
/// PLplot prints nothing on standard output.
void write_line_plot_png(const std::filesystem::path& path, const std::string& title,
                         const std::string& x_label, const std::string& y_label,
                         const std::vector<PlotSeries>& series);

}  // namespace duet::cli
