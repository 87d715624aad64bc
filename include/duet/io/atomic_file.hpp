// Writing outputs so a failure never leaves a partial file: write to a temporary name beside
// the target, rename over it when complete (STYLE.md "Errors").
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

namespace duet {

/// Calls write(stream) on a temporary file next to `path`, then renames it to `path`. If write
/// throws, or the stream fails, the temporary file is removed and an IoError (or the original
/// exception) propagates; `path` is untouched.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write, bool binary = false);

/// For writers that need a path (OpenCV's VideoWriter, imwrite): gives a temporary path with the
/// same extension; commit() renames it over the target; the destructor removes it otherwise.
class AtomicOutputPath {
 public:
  explicit AtomicOutputPath(std::filesystem::path target);
  ~AtomicOutputPath();
  AtomicOutputPath(const AtomicOutputPath&) = delete;
  AtomicOutputPath& operator=(const AtomicOutputPath&) = delete;

  const std::filesystem::path& temporary() const { return temporary_; }
  const std::filesystem::path& target() const { return target_; }
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  bool committed_ = false;
};

}  // namespace duet
