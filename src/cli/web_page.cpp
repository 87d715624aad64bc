// Self-contained HTML pages around a linked-in front-end bundle (docs/cli.md §Pages): the data a
// page shows is inlined as JSON and the bundle's code follows it, so the file opens with no
// network.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"
#include "web_assets.hpp"

namespace duet::cli {

namespace {

bool contains_script_end(std::string_view code) {
  static constexpr std::string_view needle = "</script";
  const auto it =
      std::search(code.begin(), code.end(), needle.begin(), needle.end(),
                  [](char a, char b) { return std::tolower(static_cast<unsigned char>(a)) == b; });
  return it != code.end();
}

}  // namespace

std::string_view require_web_bundle(std::string_view name) {
  const std::string_view code = web_bundle(name);
  if (code.empty())
    throw InvalidArgument(fmt::format(
        "this duet was built without the {} web bundle (configure with -DDUET_BUILD_WEB=ON, "
        "which needs Node.js and npm)",
        name));
  if (contains_script_end(code))
    throw InvalidArgument(fmt::format(
        "the {} web bundle contains \"</script\" and cannot be inlined in a page", name));
  return code;
}

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string script_safe_json(std::string_view json) {
  std::string out;
  out.reserve(json.size() + 16);
  for (std::size_t i = 0; i < json.size(); ++i) {
    if (json[i] == '<' && i + 1 < json.size() && json[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else if (json.substr(i, 4) == "<!--") {
      out += "<\\u0021--";
      i += 3;
    } else {
      out += json[i];
    }
  }
  return out;
}

void write_web_page(const std::string& path, std::string_view title, std::string_view css,
                    std::string_view body_html, std::string_view data_json,
                    std::string_view bundle_name) {
  const std::string_view code = require_web_bundle(bundle_name);
  const std::string data = script_safe_json(data_json);
  write_file_atomically(path, [&](std::ostream& out) {
    out << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
        << "<title>" << html_escape(title) << "</title>\n<style>\n"
        << css << "\n</style>\n</head>\n<body>\n"
        << body_html << "\n<script>\nconst DUET_DATA = " << data << ";\n</script>\n<script>\n"
        << code << "\n</script>\n</body>\n</html>\n";
  });
}

}  // namespace duet::cli
