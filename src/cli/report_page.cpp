// The HTML report (issue #6, SPEC §10): the model pictures of thesis Figs. 4.8/4.11, 5.6 and
// 7.10–7.11 computed from a model, and the page around them. The charts themselves are drawn in
// the browser by web/src/report.js (Vega-Lite); this file decides what they show.
#include "report_page.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <sstream>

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

template <typename Index>
nlohmann::json index_json(const std::vector<Index>& values) {
  nlohmann::json out = nlohmann::json::array();
  for (const Index v : values) out.push_back(static_cast<long>(v));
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

std::vector<Eigen::Vector2d> covariance_ellipse(const Eigen::Vector2d& mean,
                                                const Eigen::Matrix2d& covariance, double sigma,
                                                int points) {
  if (points < 3 || !(sigma > 0.0))
    throw InvalidArgument(fmt::format(
        "an ellipse needs at least 3 outline points and sigma > 0, got {} points and sigma {}",
        points, sigma));
  const double scale = covariance.cwiseAbs().maxCoeff();
  if (!covariance.allFinite() ||
      std::abs(covariance(0, 1) - covariance(1, 0)) > 1e-9 * std::max(scale, 1e-300))
    throw NumericalError(fmt::format("the 2 × 2 covariance [{}, {}; {}, {}] is not symmetric",
                                     covariance(0, 0), covariance(0, 1), covariance(1, 0),
                                     covariance(1, 1)));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(covariance);
  Eigen::Vector2d lambda = solver.eigenvalues();  // ascending
  // Rounding can make a singular covariance's small eigenvalue slightly negative.
  if (lambda(0) < -1e-9 * std::max(scale, 1e-300))
    throw NumericalError(fmt::format(
        "the 2 × 2 covariance [{}, {}; {}, {}] has a negative eigenvalue {}", covariance(0, 0),
        covariance(0, 1), covariance(1, 0), covariance(1, 1), lambda(0)));
  lambda = lambda.cwiseMax(0.0);
  Eigen::Vector2d major = solver.eigenvectors().col(1);
  // The eigenvector's sign is arbitrary: fix it (largest component positive) so the outline
  // starts at the same end every time, and take the minor axis a quarter turn on from it.
  if (major(std::abs(major(0)) >= std::abs(major(1)) ? 0 : 1) < 0) major = -major;
  const Eigen::Vector2d minor(-major(1), major(0));
  const double a = sigma * std::sqrt(lambda(1));
  const double b = sigma * std::sqrt(lambda(0));
  std::vector<Eigen::Vector2d> outline;
  outline.reserve(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    const double theta = 2.0 * std::numbers::pi * i / points;
    outline.push_back(mean + a * std::cos(theta) * major + b * std::sin(theta) * minor);
  }
  return outline;
}

std::vector<StateTransition> transitions_above(const Eigen::Ref<const Eigen::MatrixXd>& transition,
                                               double threshold) {
  std::vector<StateTransition> out;
  for (Eigen::Index i = 0; i < transition.rows(); ++i)
    for (Eigen::Index j = 0; j < transition.cols(); ++j)
      if (i != j && transition(i, j) > threshold) out.push_back({i, j, transition(i, j)});
  return out;
}

ModelPictures model_pictures(const Eigenspace& space, const GaussianHmm& hmm,
                             std::span<const Eigen::MatrixXd> reduced_sequences,
                             const ModelPictureOptions& options) {
  if (options.max_points < 1 || options.outline_points < 3 || !(options.sigma > 0.0) ||
      !(options.transition_threshold >= 0.0 && options.transition_threshold < 1.0))
    throw InvalidArgument(fmt::format(
        "model pictures: sigma must be > 0 (got {}), the transition threshold in [0, 1) (got {}), "
        "outline points ≥ 3 (got {}) and max points ≥ 1 (got {})",
        options.sigma, options.transition_threshold, options.outline_points, options.max_points));
  if (space.dims() != hmm.dims())
    throw DimensionError("the HMM's dimension (the eigenspace's kept dimensions)", space.dims(),
                         hmm.dims());
  ModelPictures p;
  p.sigma = options.sigma;
  p.transition_threshold = options.transition_threshold;
  p.states = hmm.states();
  p.dims = hmm.dims();
  const Eigen::VectorXd energy = space.energy_curve();
  p.energy_curve.assign(energy.data(), energy.data() + energy.size());
  p.kept_energy = space.kept_energy();
  p.transition = hmm.transition();
  p.transitions = transitions_above(p.transition, options.transition_threshold);

  // The first two coordinates of a reduced vector (0 for the second of a 1-D model).
  const auto plane = [&](const auto& v) { return Eigen::Vector2d(v(0), p.dims > 1 ? v(1) : 0.0); };
  for (Eigen::Index j = 0; j < hmm.states(); ++j) {
    const Gaussian& g = hmm.emission().state(j);
    Eigen::Matrix2d block = Eigen::Matrix2d::Zero();
    block(0, 0) = g.covariance()(0, 0);
    if (p.dims > 1) block = g.covariance().topLeftCorner<2, 2>();
    StateEllipse e;
    e.state = j;
    e.mean = plane(g.mean());
    e.outline = covariance_ellipse(e.mean, block, options.sigma, options.outline_points);
    p.ellipses.push_back(std::move(e));
  }

  for (const Eigen::MatrixXd& sequence : reduced_sequences) {
    if (sequence.cols() != p.dims)
      throw DimensionError("the width of a reduced sequence (the model's dimensions)", p.dims,
                           sequence.cols());
    p.frames_total += sequence.rows();
  }
  const long stride =
      std::max<long>(1, (p.frames_total + options.max_points - 1) / options.max_points);
  long global = 0;
  for (std::size_t s = 0; s < reduced_sequences.size(); ++s) {
    const Eigen::MatrixXd& sequence = reduced_sequences[s];
    if (sequence.rows() == 0) continue;
    const ViterbiPath path = hmm.viterbi(sequence);
    for (Eigen::Index t = 0; t < sequence.rows(); ++t, ++global) {
      if (global % stride != 0) continue;
      p.points.push_back(plane(sequence.row(t)));
      p.point_state.push_back(path.states(t));
      p.point_sequence.push_back(static_cast<Eigen::Index>(s));
      p.point_frame.push_back(t);
    }
  }
  return p;
}

ModelPictures model_pictures(const MotionModel& model, std::span<const MotionClip> clips,
                             const ModelPictureOptions& options) {
  std::vector<Eigen::MatrixXd> reduced;
  reduced.reserve(clips.size());
  for (const MotionClip& clip : clips) {
    if (clip.positions_mm.cols() != model.eigenspace.input_dims())
      throw DimensionError("coordinates of a clip for the model (3 × its points)",
                           model.eigenspace.input_dims(), clip.positions_mm.cols());
    reduced.push_back(model.eigenspace.project_frames(poses_in_frame(clip, model.frame)));
  }
  ModelPictures p = model_pictures(model.eigenspace, model.hmm, reduced, options);
  p.label = "motion model";
  return p;
}

ModelPictures model_pictures(const DualHmm& model, const ModelPictureOptions& options) {
  const DualHmmParts& parts = model.parts();
  // The dual model shares π and A between A and B; with A's emissions it is an ordinary HMM
  // in A's eigenspace, which is what the thesis draws for one person.
  const GaussianHmm hmm_a(parts.initial, parts.transition, parts.emission_a);
  const std::vector<Eigen::MatrixXd> sequences{parts.a_reduced};
  ModelPictures p = model_pictures(parts.eigenspace_a, hmm_a, sequences, options);
  p.label = "dual model, person A";
  return p;
}

nlohmann::json ModelPictures::to_json() const {
  nlohmann::json xs = nlohmann::json::array(), ys = nlohmann::json::array();
  for (const auto& q : points) {
    xs.push_back(q.x());
    ys.push_back(q.y());
  }
  nlohmann::json ellipse_list = nlohmann::json::array();
  for (const StateEllipse& e : ellipses) {
    nlohmann::json ex = nlohmann::json::array(), ey = nlohmann::json::array();
    for (const auto& q : e.outline) {
      ex.push_back(q.x());
      ey.push_back(q.y());
    }
    ellipse_list.push_back(
        {{"state", e.state}, {"mean", {e.mean.x(), e.mean.y()}}, {"x", ex}, {"y", ey}});
  }
  nlohmann::json transition_list = nlohmann::json::array();
  for (const StateTransition& t : transitions)
    transition_list.push_back({{"from", t.from}, {"to", t.to}, {"p", t.probability}});
  nlohmann::json matrix = nlohmann::json::array();
  for (Eigen::Index i = 0; i < transition.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < transition.cols(); ++j) row.push_back(transition(i, j));
    matrix.push_back(std::move(row));
  }
  return {{"label", label},
          {"sigma", sigma},
          {"transition_threshold", transition_threshold},
          {"states", states},
          {"dims", dims},
          {"energy_curve", vector_json(energy_curve)},
          {"kept_energy", kept_energy},
          {"frames_total", frames_total},
          {"points",
           {{"x", xs},
            {"y", ys},
            {"state", index_json(point_state)},
            {"sequence", index_json(point_sequence)},
            {"frame", index_json(point_frame)}}},
          {"ellipses", ellipse_list},
          {"transitions", transition_list},
          {"transition_matrix", matrix}};
}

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
