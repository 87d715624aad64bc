#include "duet/io/atomic_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <fstream>

#include "duet/io/error.hpp"

namespace duet {
namespace {

std::filesystem::path temporary_name(const std::filesystem::path& target) {
  static std::atomic<unsigned> counter{0};
  auto name = fmt::format(".{}.tmp{}-{}{}", target.stem().string(), ::getpid(), counter++,
                          target.extension().string());
  return target.parent_path() / name;
}

}  // namespace

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write, bool binary) {
  AtomicOutputPath out(path);
  {
    std::ofstream stream(out.temporary(), binary ? std::ios::binary : std::ios::out);
    if (!stream) throw IoError(fmt::format("{}: cannot open for writing", path.string()));
    write(stream);
    stream.flush();
    if (!stream) throw IoError(fmt::format("{}: write failed", path.string()));
  }
  out.commit();
}

AtomicOutputPath::AtomicOutputPath(std::filesystem::path target)
    : target_(std::move(target)), temporary_(temporary_name(target_)) {}

AtomicOutputPath::~AtomicOutputPath() {
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove_all(temporary_, ignored);
  }
}

void AtomicOutputPath::commit() {
  std::error_code ec;
  std::filesystem::rename(temporary_, target_, ec);
  if (ec) {
    throw IoError(fmt::format("{}: cannot rename finished output into place: {}", target_.string(),
                              ec.message()));
  }
  committed_ = true;
}

}  // namespace duet
