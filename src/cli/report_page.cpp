// The HTML report (docs/cli.md §Pages): the page around the model pictures
// (duet/model/model_pictures.hpp) and the other sections. The charts themselves are drawn in the
// browser by web/src/report.js (Vega-Lite); this file decides what they show.
#include "report_page.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "duet/io/error.hpp"
#include "duet/model/model_file.hpp"
#include "web_assets.hpp"

namespace duet::cli {
namespace {

std::string base64(const std::string& bytes) {
  static constexpr char alphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const auto a = static_cast<unsigned char>(bytes[i]);
    const auto b = static_cast<unsigned char>(bytes[i + 1]);
    const auto c = static_cast<unsigned char>(bytes[i + 2]);
    out += alphabet[a >> 2];
    out += alphabet[((a & 3) << 4) | (b >> 4)];
    out += alphabet[((b & 15) << 2) | (c >> 6)];
    out += alphabet[c & 63];
  }
  if (i < bytes.size()) {
    const auto a = static_cast<unsigned char>(bytes[i]);
    const bool two = i + 1 < bytes.size();
    const auto b = two ? static_cast<unsigned char>(bytes[i + 1]) : 0;
    out += alphabet[a >> 2];
    out += alphabet[((a & 3) << 4) | (b >> 4)];
    out += two ? alphabet[(b & 15) << 2] : '=';
    out += '=';
  }
  return out;
}

// The still as a data: URL; the type comes from the file's signature, not its name.
std::string still_data_url(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("cannot read the still '{}'", path));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError(fmt::format("cannot read the still '{}'", path));
  static const std::string png_signature("\x89PNG\r\n\x1a\n", 8);
  static const std::string jpeg_signature("\xff\xd8\xff", 3);
  std::string type;
  if (bytes.starts_with(png_signature)) {
    type = "image/png";
  } else if (bytes.starts_with(jpeg_signature)) {
    type = "image/jpeg";
  } else {
    throw ParseError(path, FileLocation::at_byte(0),
                     "a PNG or JPEG image (the file starts with neither signature)");
  }
  return "data:" + type + ";base64," + base64(bytes);
}

// A relative reference (RFC 3986 §4.2) keeps the report folder movable and the page free of
// anything outside it: no scheme ("http:", "file:", "javascript:") and no leading slash.
bool is_relative_reference(const std::string& href) {
  if (href.empty() || href.front() == '/' || href.front() == '\\') return false;
  const std::size_t colon = href.find(':');
  if (colon == std::string::npos) return true;
  const std::size_t delimiter = href.find_first_of("/?#");
  return delimiter != std::string::npos && delimiter < colon;
}

}  // namespace

int report_chart_count(const ReportContent& content) {
  return static_cast<int>(content.error_charts.size() + 3 * content.models.size());
}

nlohmann::json report_data(const ReportContent& content) {
  if (!content.viewer_href.empty() && !is_relative_reference(content.viewer_href))
    throw InvalidArgument(fmt::format(
        "the viewer link '{}' must be a relative path (no scheme, no leading '/'), so the "
        "report needs nothing outside its folder",
        content.viewer_href));
  nlohmann::json charts = nlohmann::json::array();
  for (const ErrorChart& chart : content.error_charts) {
    nlohmann::json series = nlohmann::json::array();
    for (const auto& [name, values] : chart.series) {
      if (!chart.x.empty() && values.size() != chart.x.size())
        throw DimensionError(
            fmt::format("values of series '{}' in chart '{}' (one per x value)", name, chart.title),
            static_cast<std::int64_t>(chart.x.size()), static_cast<std::int64_t>(values.size()));
      series.push_back({{"name", name}, {"values", values_or_null_json(values)}});
    }
    charts.push_back({{"title", chart.title},
                      {"x_label", chart.x_label},
                      {"y_label", chart.y_label},
                      {"x", values_or_null_json(chart.x)},
                      {"series", series}});
  }
  nlohmann::json models = nlohmann::json::array();
  for (const ModelPictures& m : content.models) models.push_back(m.to_json());
  nlohmann::json stills = nlohmann::json::array();
  for (const Still& still : content.stills)
    stills.push_back({{"caption", still.caption}, {"src", still_data_url(still.path)}});
  return {{"title", content.title},
          {"subtitle", content.subtitle},
          {"metrics", content.metrics.is_null() ? nlohmann::json::object() : content.metrics},
          {"error_charts", charts},
          {"models", models},
          {"stills", stills},
          {"viewer_href", content.viewer_href},
          {"charts", report_chart_count(content)}};
}

void write_report(const std::string& path, const ReportContent& content) {
  const nlohmann::json data = report_data(content);
  // Invalid UTF-8 (a caption from an odd file name) is replaced rather than refused.
  const std::string json = data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string body = fmt::format(
      "<header class=\"page\"><div><h1>{}</h1>{}<nav class=\"toc\" id=\"toc\"></nav></div>"
      "</header>\n<main id=\"report\"><noscript><p class=\"error\">This report draws its charts "
      "with JavaScript; enable it to see them.</p></noscript></main>\n"
      "<footer>Written by duet. Charts: Vega-Lite, bundled into this file; it needs no network."
      "</footer>",
      html_escape(content.title),
      content.subtitle.empty() ? std::string() : "<p>" + html_escape(content.subtitle) + "</p>");
  // The stylesheet is web/src/report.css, linked in by cmake/DuetWeb.cmake.
  write_web_page(path, content.title, web_file("report.css"), body, json, "report");
}

}  // namespace duet::cli
