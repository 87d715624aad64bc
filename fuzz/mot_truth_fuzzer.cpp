// libFuzzer target for the MOTChallenge ground-truth reader and the seqinfo.ini reader, both on
// the same input. Any exception other than duet::Error (or a crash, hang or sanitizer report) is
// a finding; truth that reads must keep the reader's promises (positive boxes, frames ≥ 1, each
// (frame, id) once).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string_view>
#include <utility>

#include "duet/io/error.hpp"
#include "duet/io/mot_truth.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const duet::MotTruth truth = duet::parse_mot_truth(text, "fuzz_gt.txt");
    std::set<std::pair<long, long>> seen;
    for (const duet::MotBox& b : truth.boxes) {
      if (b.frame < 1 || b.id < 0 || !(b.width_px > 0.0) || !(b.height_px > 0.0)) std::abort();
      if (!seen.emplace(b.frame, b.id).second) std::abort();
    }
    std::size_t total = 0;
    for (const long id : truth.person_ids()) total += truth.boxes_of(id).size();
    if (total != truth.boxes.size()) std::abort();
  } catch (const duet::Error&) {
  }
  try {
    const duet::MotSequenceInfo info = duet::parse_mot_sequence_info(text, "fuzz_seqinfo.ini");
    if (info.frame_rate && !(*info.frame_rate > 0.0)) std::abort();
  } catch (const duet::Error&) {
  }
  return 0;
}
