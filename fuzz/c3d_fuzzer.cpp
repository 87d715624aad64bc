// libFuzzer target for the C3D reader, strict and lenient. Only ParseError may escape.
#include <cstddef>
#include <cstdint>
#include <span>

#include "duet/io/c3d.hpp"
#include "duet/io/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  for (bool lenient : {false, true}) {
    duet::ReadOptions options;
    options.lenient = lenient;
    std::vector<std::string> warnings;
    try {
      duet::parse_c3d(bytes, "fuzz.c3d", options, warnings);
    } catch (const duet::ParseError&) {
    }
  }
  return 0;
}
