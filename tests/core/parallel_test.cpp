// parallel_for and parallel_reduce: chunks worked out by hand, every index run once, the lowest
// index's exception rethrown, and a floating-point sum (whose value depends on the order of
// additions) bit-identical at every thread count.
#include "duet/core/parallel.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace duet {
namespace {

TEST(ParallelTest, ChunksDifferInSizeByAtMostOneLargerFirst) {
  const std::vector<IndexRange> c = split_into_chunks(10, 4);  // 10 = 3 + 3 + 2 + 2
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0].begin, 0u);
  EXPECT_EQ(c[0].end, 3u);
  EXPECT_EQ(c[1].end, 6u);
  EXPECT_EQ(c[2].end, 8u);
  EXPECT_EQ(c[3].end, 10u);
  EXPECT_EQ(split_into_chunks(3, 8).size(), 3u);  // never more chunks than jobs
  EXPECT_EQ(split_into_chunks(5, 0).size(), 1u);  // at least one
  EXPECT_TRUE(split_into_chunks(0, 4).empty());
}

TEST(ParallelTest, ResolveThreadCountTakesARequestAndZeroMeansTheHardware) {
  EXPECT_EQ(resolve_thread_count(3), 3);
  EXPECT_GE(resolve_thread_count(0), 1);
}

TEST(ParallelTest, EveryIndexRunsOnceOnAWorkerInRange) {
  for (int threads : {1, 2, 3, 8}) {
    std::vector<std::atomic<int>> runs(1000);
    std::atomic<bool> bad_worker{false};
    parallel_for(runs.size(), threads, [&](std::size_t i, int worker) {
      if (worker < 0 || worker >= threads) bad_worker = true;
      ++runs[i];
    });
    EXPECT_FALSE(bad_worker) << threads;
    for (std::size_t i = 0; i < runs.size(); ++i) ASSERT_EQ(runs[i], 1) << i << " " << threads;
  }
}

TEST(ParallelTest, TheLowestFailingIndexIsRethrown) {
  for (int threads : {1, 4}) {
    try {
      parallel_for(100, threads, [&](std::size_t i, int) {
        if (i == 17 || i == 60 || i == 99) throw std::runtime_error(std::to_string(i));
      });
      FAIL() << "expected an exception";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "17") << threads;
    }
  }
}

TEST(ParallelTest, ReduceIsBitIdenticalAtAnyThreadCount) {
  // Terms of wildly different size: their float sum depends on the order they are added in.
  std::vector<double> terms(5000);
  for (std::size_t i = 0; i < terms.size(); ++i) {
    terms[i] = std::pow(10.0, static_cast<double>(i % 31) - 15.0) * (i % 2 ? -1.0 : 1.0);
  }
  auto sum = [&](int threads) {
    return parallel_reduce(
        terms.size(), 64, threads, 0.0,
        [&](IndexRange r) {
          double s = 0.0;
          for (std::size_t i = r.begin; i < r.end; ++i) s += terms[i];
          return s;
        },
        [](double& acc, double part) { acc += part; });
  };
  const double one = sum(1);
  for (int threads : {2, 3, 7, 16}) EXPECT_EQ(sum(threads), one) << threads;
  double serial = 0.0;
  for (double t : terms) serial += t;
  EXPECT_NEAR(one, serial, 1e-9 * std::abs(serial) + 1e-3);
}

}  // namespace
}  // namespace duet
