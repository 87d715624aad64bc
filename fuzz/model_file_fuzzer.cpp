// libFuzzer target for model files and the models read from them. Byte 0 chooses: 0 — the rest
// is a whole file (magic, version, checksum and all); otherwise the rest is the JSON body of a
// correctly framed and checksummed file of kind hmm, combined or dual, so that mutations reach
// the models' readers rather than stopping at the checksum. Each input is written to a file of
// this process and read through load_motion_model and DualHmm::load. Any exception other than
// duet::Error (or a crash, hang or sanitizer report) is a finding.
#include <fmt/format.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "duet/io/error.hpp"
#include "duet/model/dual_hmm.hpp"
#include "duet/model/model_file.hpp"
#include "duet/model/motion_model.hpp"

namespace {

/// Where the scratch file goes: memory (/dev/shm) where there is one. Rewriting a file in place
/// on ext4 makes the kernel flush it to disk at each close, which tied this fuzzer to the disk:
/// 280 inputs a second against 6 000 in memory while other builds were writing.
std::filesystem::path scratch_folder() {
  std::error_code ignored;
  if (std::filesystem::is_directory("/dev/shm", ignored)) return "/dev/shm";
  return std::filesystem::temp_directory_path();
}

/// The file each input is written to; removed when the process ends.
struct Scratch {
  std::filesystem::path path =
      scratch_folder() / ("duet_model_fuzz_" + std::to_string(::getpid()) + ".model");
  ~Scratch() {
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
  }
};

const std::filesystem::path& scratch() {
  static const Scratch file;
  return file.path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::string file;
  if (data[0] == 0) {
    file = rest;
  } else {
    static const char* kinds[] = {"hmm", "combined", "dual"};
    file = std::string("DUET-MODEL 1 ") + kinds[data[0] % 3] + "\n" + rest + "\n";
    file += "checksum fnv1a64 " + fmt::format("{:016x}", duet::fnv1a64(file)) + "\n";
  }
  {
    std::ofstream out(scratch(), std::ios::binary | std::ios::trunc);
    out << file;
  }
  try {
    duet::load_motion_model(scratch());
  } catch (const duet::Error&) {
  }
  try {
    duet::DualHmm::load(scratch().string());
  } catch (const duet::Error&) {
  }
  return 0;
}
