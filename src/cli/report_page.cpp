// The HTML report (SPEC §10): the page around the model pictures (duet/model/model_pictures.hpp)
// and the other sections. The charts themselves are drawn in the browser by web/src/report.js
// (Vega-Lite); this file decides what they show.
#include "report_page.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "duet/io/error.hpp"
#include "web_assets.hpp"

namespace duet::cli {
namespace {

nlohmann::json vector_json(const std::vector<double>& values) {
  // NaN and ±∞ become null, which Vega-Lite draws as a gap in a line.
  nlohmann::json out = nlohmann::json::array();
  for (const double v : values) out.push_back(std::isfinite(v) ? nlohmann::json(v) : nullptr);
  return out;
}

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

constexpr std::string_view kCss = R"css(
:root { --ink: #1d2330; --muted: #5b6475; --line: #d9dde5; --paper: #ffffff; --band: #f5f7fa;
        --accent: #2f6db5; }
* { box-sizing: border-box; }
body { margin: 0; background: var(--band); color: var(--ink);
       font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; }
header.page { background: var(--ink); color: #fff; padding: 28px 0 22px; }
header.page > div, main, footer { max-width: 1040px; margin: 0 auto; padding: 0 24px; }
header.page h1 { margin: 0; font-size: 26px; font-weight: 600; letter-spacing: 0.01em; }
header.page p { margin: 6px 0 0; color: #c5cbd6; }
nav.toc { margin-top: 14px; display: flex; flex-wrap: wrap; gap: 6px 18px; font-size: 14px; }
nav.toc a { color: #9cc3f0; text-decoration: none; }
nav.toc a:hover { text-decoration: underline; }
main { padding-top: 8px; padding-bottom: 24px; }
section.block { background: var(--paper); border: 1px solid var(--line); border-radius: 8px;
                margin: 20px 0; padding: 18px 22px 20px; }
section.block > h2 { margin: 0 0 4px; font-size: 19px; font-weight: 600; }
section.block > p.note, figure.chart figcaption, p.note { color: var(--muted); font-size: 13.5px;
                                                        margin: 2px 0 12px; }
.tables { display: flex; flex-wrap: wrap; gap: 18px 28px; align-items: flex-start; }
.tables > div { max-width: 100%; overflow-x: auto; }
.tables h3 { font-size: 14px; margin: 6px 0 6px; color: var(--muted); font-weight: 600;
             text-transform: none; }
table.metrics { border-collapse: collapse; font-size: 13.5px; font-variant-numeric: tabular-nums; }
table.metrics th, table.metrics td { padding: 4px 12px; border-bottom: 1px solid var(--line);
                                     text-align: right; white-space: nowrap; }
table.metrics th:first-child, table.metrics td:first-child { text-align: left; }
table.metrics thead th { border-bottom: 2px solid var(--ink); font-weight: 600; }
table.metrics tbody tr:nth-child(even) { background: var(--band); }
table.metrics.kv td, table.metrics.kv th { text-align: left; }
table.metrics td.text { text-align: left; white-space: normal; max-width: 420px;
                        overflow-wrap: anywhere; }
.charts { display: flex; flex-wrap: wrap; gap: 18px 26px; }
figure.chart { margin: 0; min-width: 0; flex: 0 0 auto; }
/* A caption wraps at its chart's width instead of widening the figure. */
figure.chart figcaption { width: 0; min-width: 100%; }
figure.chart.wide { flex: 1 1 100%; }
figure.chart .vega-embed { display: block; }
.gallery { display: grid; grid-template-columns: repeat(auto-fill, minmax(300px, 1fr)); gap: 16px; }
.gallery figure { margin: 0; background: var(--band); border: 1px solid var(--line);
                  border-radius: 6px; overflow: hidden; }
.gallery img { display: block; width: 100%; height: auto; background: #000; }
.gallery figcaption { padding: 6px 10px; font-size: 13.5px; color: var(--muted); }
iframe.viewer { width: 100%; height: 620px; border: 1px solid var(--line); border-radius: 6px;
                background: #111; }
a { color: var(--accent); }
p.error { color: #a4262c; font-weight: 600; }
footer { color: var(--muted); font-size: 12.5px; padding-bottom: 28px; }
)css";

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
      series.push_back({{"name", name}, {"values", vector_json(values)}});
    }
    charts.push_back({{"title", chart.title},
                      {"x_label", chart.x_label},
                      {"y_label", chart.y_label},
                      {"x", vector_json(chart.x)},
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
  write_web_page(path, content.title, kCss, body, json, "report");
}

}  // namespace duet::cli
