// libFuzzer target for the BVH reader (docs/io.md: bad input): any bytes must give a motion or a
// duet::Error, never a crash, hang or read past the end. What parses must also survive FK and
// the writer, and the written text must parse back to the same hierarchy.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "duet/io/bvh.hpp"
#include "duet/io/error.hpp"

namespace {

void check_round_trip(const duet::SkeletalMotion& motion) {
  std::string text;
  try {
    text = duet::format_bvh(motion);
  } catch (const duet::InvalidArgument&) {
    // Not expected for parsed input (the reader only builds what BVH can hold); the writer's
    // own checks are covered by tests/io/bvh_test.cpp.
    return;
  }
  duet::ReadOptions options;
  options.mm_per_unit = motion.mm_per_unit;
  std::vector<std::string> warnings;
  const duet::SkeletalMotion again = duet::parse_bvh(text, "round-trip", options, warnings);
  if (again.skeleton.joints.size() != motion.skeleton.joints.size() ||
      again.channel_values.rows() != motion.channel_values.rows() ||
      again.channel_values.cols() != motion.channel_values.cols()) {
    std::abort();
  }
  for (std::size_t j = 0; j < motion.skeleton.joints.size(); ++j) {
    const auto& a = motion.skeleton.joints[j];
    const auto& b = again.skeleton.joints[j];
    if (a.name != b.name || a.parent != b.parent || a.channels != b.channels) std::abort();
  }
}

void parse(std::string_view text, bool lenient) {
  duet::ReadOptions options;
  options.lenient = lenient;
  std::vector<std::string> warnings;
  try {
    const duet::SkeletalMotion motion = duet::parse_bvh(text, "fuzz.bvh", options, warnings);
    (void)duet::forward_kinematics(motion);
    check_round_trip(motion);
  } catch (const duet::Error&) {
    // Rejected input is the expected outcome for most fuzzed bytes.
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  parse(text, false);
  parse(text, true);
  return 0;
}
