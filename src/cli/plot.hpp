// Line plots as PNG images for the evaluation commands (thesis Figs. 6.11–6.19: error per
// frame of each decoder): drawn with OpenCV, which the duet executable already links.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace duet::cli {

struct PlotSeries {
  std::string label;
  Eigen::VectorXd values;  ///< y per x = 0, 1, 2, …
};

/// Writes a PNG (atomically) of every series against its index, with axes, tick labels and a
/// legend. Throws IoError when the image cannot be written.
void write_line_plot_png(const std::filesystem::path& path, const std::string& title,
                         const std::string& x_label, const std::string& y_label,
                         const std::vector<PlotSeries>& series);

}  // namespace duet::cli
