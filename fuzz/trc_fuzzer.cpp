// libFuzzer target for the TRC reader, strict and lenient, with and without a unit given. Any
// exception other than duet::Error (or a crash, hang or sanitizer report) is a finding; a clip
// that reads must keep MotionClip's invariants.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "duet/io/error.hpp"
#include "duet/io/trc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (bool lenient : {false, true}) {
    duet::ReadOptions options;
    options.lenient = lenient;
    if (lenient) options.mm_per_unit = 25.4;
    std::vector<std::string> warnings;
    try {
      const duet::MotionClip clip = duet::parse_trc(text, "fuzz.trc", options, warnings);
      duet::validate(clip, "fuzz");
    } catch (const duet::Error&) {
    }
  }
  return 0;
}
