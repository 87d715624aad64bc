// A small deterministic parallel-for over index ranges on std::thread, shared by every stage that
// splits work (Baum–Welch by sequence, the particle filter by particle). STYLE.md "Numerics":
// results never depend on the thread count, because work is cut into chunks fixed by the job
// count alone and partial results are reduced in chunk order.
#pragma once

#include <cstddef>
#include <functional>
#include <utility>
#include <vector>

namespace duet {

/// A half-open range [begin, end) of job indices.
struct IndexRange {
  std::size_t begin = 0;
  std::size_t end = 0;
  std::size_t size() const { return end - begin; }
};

/// The number of threads to use for a request: `requested` ≥ 1 is taken as is, 0 means the
/// hardware concurrency (at least 1). Negative values are a programmer error.
int resolve_thread_count(int requested);

/// Splits [0, count) into min(count, max_chunks) contiguous ranges whose sizes differ by at most
/// one (earlier ranges are the larger). Depends only on (count, max_chunks), never on threads.
std::vector<IndexRange> split_into_chunks(std::size_t count, std::size_t max_chunks);

/// Calls body(index, worker) for every index in [0, count) on up to `threads` threads (the
/// calling thread is one of them). `worker` ∈ [0, threads) names the thread, so the body can use
/// per-worker scratch space; which worker runs which index is NOT deterministic, so results must
/// be written per index (and reduced afterwards in index order). If bodies throw, the exception
/// of the lowest index is rethrown after all threads have joined.
void parallel_for(std::size_t count, int threads,
                  const std::function<void(std::size_t index, int worker)>& body);

/// Deterministic map-reduce: [0, count) is cut by split_into_chunks(count, max_chunks), each
/// chunk mapped by `map(range)` to a partial result (possibly in parallel), and the partials
/// folded into `init` in chunk order by `reduce(accumulator, partial)`. The result is
/// bit-identical for any number of threads.
template <typename T, typename Map, typename Reduce>
T parallel_reduce(std::size_t count, std::size_t max_chunks, int threads, T init, Map&& map,
                  Reduce&& reduce) {
  const std::vector<IndexRange> chunks = split_into_chunks(count, max_chunks);
  std::vector<T> partial(chunks.size());
  parallel_for(chunks.size(), threads,
               [&](std::size_t chunk, int /*worker*/) { partial[chunk] = map(chunks[chunk]); });
  for (T& p : partial) reduce(init, std::move(p));
  return init;
}

}  // namespace duet
