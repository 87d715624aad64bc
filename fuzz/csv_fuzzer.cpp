// libFuzzer target for the text readers: pose CSV and point text, strict and lenient. Any
// exception other than duet::Error (or a crash, hang or sanitizer report) is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "duet/io/error.hpp"
#include "duet/io/point_text.hpp"
#include "duet/io/pose_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (bool lenient : {false, true}) {
    duet::ReadOptions options;
    options.lenient = lenient;
    std::vector<std::string> warnings;
    try {
      duet::MotionClip clip = duet::parse_pose_csv(text, "fuzz.csv", options, warnings);
      duet::validate(clip, "fuzz");
    } catch (const duet::Error&) {
    }
    for (const char* spec : {"dt n xyz*", "t skip xyz:a xyz*", "xyz*"}) {
      try {
        duet::MotionClip clip =
            duet::parse_point_text(text, "fuzz.txt", spec, {}, options, warnings);
        duet::validate(clip, "fuzz");
      } catch (const duet::Error&) {
      }
    }
  }
  return 0;
}
