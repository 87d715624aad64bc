// libFuzzer target for the point-text reader with the column spec and point names taken from
// the input too: line 1 is the spec, line 2 the point names (space-separated; empty for none),
// the rest the text. Any exception other than duet::Error (or a crash, hang or sanitizer report)
// is a finding; a clip that reads must keep MotionClip's invariants.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>

#include "duet/io/error.hpp"
#include "duet/io/point_text.hpp"

namespace {

std::string_view take_line(std::string_view& text) {
  const std::size_t end = text.find('\n');
  const std::string_view line = text.substr(0, end);
  text.remove_prefix(end == std::string_view::npos ? text.size() : end + 1);
  return line;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::string spec(take_line(text));
  std::vector<std::string> names;
  {
    std::istringstream in{std::string(take_line(text))};
    for (std::string name; in >> name;) names.push_back(name);
  }
  for (bool lenient : {false, true}) {
    duet::ReadOptions options;
    options.lenient = lenient;
    if (lenient) options.mm_per_unit = 10.0;
    std::vector<std::string> warnings;
    try {
      const duet::MotionClip clip =
          duet::parse_point_text(text, "fuzz.txt", spec, names, options, warnings);
      duet::validate(clip, "fuzz");
    } catch (const duet::Error&) {
    }
  }
  return 0;
}
