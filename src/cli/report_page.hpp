// The HTML report of `duet report` and `duet demo` (docs/cli.md §Pages): the page around the model
// pictures the thesis draws (duet/model/model_pictures.hpp), per-frame error charts, headline
// metrics, stills and the viewer — one self-contained file drawn by web/src/report.js with
// Vega-Lite.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "duet/model/model_pictures.hpp"

namespace duet::cli {

/// One chart of per-frame curves (e.g. standard vs windowed response error): `series` holds
/// (name, value per frame); NaN values are gaps. `x` is the frame axis: empty means 0, 1, 2 …
struct ErrorChart {
  std::string title;
  std::string x_label = "frame";
  std::string y_label = "error (mm)";
  std::vector<double> x;
  std::vector<std::pair<std::string, std::vector<double>>> series;
};

/// A picture in the gallery: the file is read when the page is written and embedded as a
/// data: URL (PNG or JPEG, told by its signature).
struct Still {
  std::string path;
  std::string caption;
};

/// What a report shows, in page order: the headline metrics, the error charts, the model
/// pictures, the stills and the viewer.
struct ReportContent {
  std::string title = "duet report";
  std::string subtitle;  ///< one line under the title (e.g. what was run), may be empty
  /// Headline metrics: each top-level key is a table. An object of scalars is a two-column
  /// table; an object of objects (or an array of objects) is a table with a row each; top-level
  /// scalars are gathered into one "summary" table.
  nlohmann::json metrics = nlohmann::json::object();
  std::vector<ErrorChart> error_charts;
  std::vector<ModelPictures> models;
  std::vector<Still> stills;
  /// A relative link to the viewer page (`duet view`), shown as a link and an inline frame;
  /// empty: no viewer section.
  std::string viewer_href;
};

/// DUET_DATA of the page: the content as JSON with the stills embedded. Throws IoError for a
/// still that cannot be read, ParseError for one that is neither PNG nor JPEG,
/// InvalidArgument for a series whose length differs from its chart's x, or a viewer_href that
/// is not a relative reference (it has a scheme or starts with '/').
nlohmann::json report_data(const ReportContent& content);

/// How many charts the page draws for `content`: one per error chart and three per model
/// (PCA scatter, energy curve, transition matrix). window.duetReport.charts says the same.
int report_chart_count(const ReportContent& content);

/// Writes the report page to `path` (atomically: on any error no file is left): the HTML
/// around report_data(content) and the report bundle. Errors as report_data, plus
/// InvalidArgument when duet was built without the web bundles.
void write_report(const std::string& path, const ReportContent& content);

}  // namespace duet::cli
