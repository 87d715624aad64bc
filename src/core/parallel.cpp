#include "duet/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <exception>
#include <thread>

namespace duet {

int resolve_thread_count(int requested) {
  assert(requested >= 0);
  if (requested > 0) return requested;
  const unsigned hardware = std::thread::hardware_concurrency();
  return hardware == 0 ? 1 : static_cast<int>(hardware);
}

std::vector<IndexRange> split_into_chunks(std::size_t count, std::size_t max_chunks) {
  std::vector<IndexRange> chunks;
  if (count == 0) return chunks;
  const std::size_t n = std::clamp<std::size_t>(max_chunks, 1, count);
  const std::size_t base = count / n;
  const std::size_t extra = count % n;
  chunks.reserve(n);
  std::size_t begin = 0;
  for (std::size_t c = 0; c < n; ++c) {
    const std::size_t size = base + (c < extra ? 1 : 0);
    chunks.push_back({begin, begin + size});
    begin += size;
  }
  return chunks;
}

void parallel_for(std::size_t count, int threads,
                  const std::function<void(std::size_t index, int worker)>& body) {
  if (count == 0) return;
  const int workers = static_cast<int>(
      std::min<std::size_t>(count, static_cast<std::size_t>(std::max(1, threads))));
  if (workers == 1) {
    for (std::size_t i = 0; i < count; ++i) body(i, 0);
    return;
  }
  // Dynamic assignment balances uneven jobs; determinism comes from per-index results.
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> errors(count);
  std::atomic<bool> failed{false};
  auto run = [&](int worker) {
    for (std::size_t i = next.fetch_add(1); i < count; i = next.fetch_add(1)) {
      try {
        body(i, worker);
      } catch (...) {
        errors[i] = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(workers - 1));
  for (int w = 1; w < workers; ++w) pool.emplace_back(run, w);
  run(0);
  for (std::thread& t : pool) t.join();
  if (failed) {
    for (const std::exception_ptr& e : errors) {
      if (e) std::rethrow_exception(e);
    }
  }
}

}  // namespace duet
