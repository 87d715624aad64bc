// libFuzzer target for the ASF/AMC reader: the bytes as an AMC against a fixed small ASF, and
// the bytes as an ASF. Only ParseError may escape the readers.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "duet/io/asf_amc.hpp"
#include "duet/io/error.hpp"

namespace {

constexpr std::string_view kAsf = R"(:version 1.10
:units
  mass 1.0
  length 0.45
  angle deg
:root
  order TX TY TZ RX RY RZ
  axis XYZ
  position 0 0 0
  orientation 0 0 0
:bonedata
  begin
    id 1
    name lfemur
    direction 0 -1 0
    length 7
    axis 0 0 20 XYZ
    dof rx ry rz
    limits (-160 20) (-70 70) (-60 70)
  end
  begin
    id 2
    name ltibia
    direction 0 -1 0
    length 7.5
    axis 0 0 20 XYZ
    dof rx
    limits (-10 170)
  end
:hierarchy
  begin
    root lfemur
    lfemur ltibia
  end
)";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const duet::Skeleton skeleton = [] {
    std::vector<std::string> warnings;
    return duet::parse_asf(kAsf, "fixed.asf", {}, warnings, nullptr);
  }();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (bool lenient : {false, true}) {
    duet::ReadOptions options;
    options.lenient = lenient;
    std::vector<std::string> warnings;
    try {
      duet::parse_amc(text, "fuzz.amc", skeleton, 56.444, options, warnings);
    } catch (const duet::ParseError&) {
    }
    try {
      double mm = 0.0;
      duet::parse_asf(text, "fuzz.asf", options, warnings, &mm);
    } catch (const duet::ParseError&) {
    }
  }
  return 0;
}
