// The front-end bundles linked into the duet binary (docs/cli.md §Pages; cmake/DuetWeb.cmake):
// three.js for `duet view`, Vega-Lite for `duet report`, each a minified esbuild bundle of
// web/src/<name>.js; and the files of web/src/ linked in as they are (the report's CSS).
#pragma once
#include <string>
#include <string_view>

namespace duet::cli {

/// The bundle web/src/<name>.js ("viewer", "report"); empty when duet was built with
/// DUET_BUILD_WEB=OFF or the name is unknown.
std::string_view web_bundle(std::string_view name);

/// The file web/src/<name> as it is ("report.css": the report page's stylesheet), linked in
/// whether or not the bundles are; empty when the name is unknown.
std::string_view web_file(std::string_view name);

/// web_bundle(name), or throws InvalidArgument naming the build option when it is missing, so a
/// page is never written without its script. Also checks that the bundle cannot end its
/// <script> element early (esbuild escapes "</script" in literals; this guards that promise).
std::string_view require_web_bundle(std::string_view name);

/// JSON text made safe to sit inside <script>…</script>: every "</" becomes "<\/" and every
/// "<!--" becomes "<\u0021--" (both mean the same inside JSON strings, the only place they occur).
std::string script_safe_json(std::string_view json);

/// `text` with &, <, >, " and ' replaced by their HTML entities.
std::string html_escape(std::string_view text);

/// One self-contained HTML page: `title`, a <style> block, `body_html`, then a <script> that
/// defines `const DUET_DATA = <data_json>;` followed by the bundle's code. Written atomically.
void write_web_page(const std::string& path, std::string_view title, std::string_view css,
                    std::string_view body_html, std::string_view data_json,
                    std::string_view bundle_name);

}  // namespace duet::cli
