// The vectorised inner loops of the HMM kernels and the Gaussian emission (docs/model.md §Speed,
// src/model/simd_kernels.hpp) against plain double loops written out here, over sizes that hit
// every register block and tail. Run with DUET_SIMD=portable or DUET_SIMD=avx2 to check the other
// paths on an AVX-512 machine.
#include "../../src/model/simd_kernels.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace duet::simd {
namespace {

std::vector<double> random_values(std::size_t count, std::mt19937_64& rng, double lo = -1.0,
                                  double hi = 1.0) {
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> v(count);
  for (double& x : v) x = u(rng);
  return v;
}

// FMA and the blocked sums round differently from the plain loops: a few ulps of the sum of
// absolute terms.
double tolerance(double magnitude) { return 1e-14 * (1.0 + magnitude); }

TEST(SimdKernels, MatvecAndMatvecTimesMatchPlainLoops) {
  std::mt19937_64 rng(7);
  for (const Index rows : {8, 16, 64, 72, 200}) {
    for (const Index cols : {1, 5, 60}) {
      const Index ld = rows + 8;  // a leading dimension larger than the rows
      const std::vector<double> M = random_values(static_cast<std::size_t>(ld * cols), rng);
      const std::vector<double> x = random_values(static_cast<std::size_t>(cols), rng);
      const std::vector<double> e = random_values(static_cast<std::size_t>(rows), rng, 0.0, 1.0);
      std::vector<double> y(static_cast<std::size_t>(rows)), z(y.size());
      matvec(M.data(), rows, cols, ld, x.data(), y.data());
      const double sum = matvec_times(M.data(), rows, cols, ld, x.data(), e.data(), z.data());
      double expected_sum = 0.0;
      for (Index i = 0; i < rows; ++i) {
        double expected = 0.0;
        double magnitude = 0.0;
        for (Index c = 0; c < cols; ++c) {
          expected += M[static_cast<std::size_t>(i + c * ld)] * x[static_cast<std::size_t>(c)];
          magnitude +=
              std::abs(M[static_cast<std::size_t>(i + c * ld)] * x[static_cast<std::size_t>(c)]);
        }
        const double ei = e[static_cast<std::size_t>(i)];
        EXPECT_NEAR(y[static_cast<std::size_t>(i)], expected, tolerance(magnitude))
            << rows << "×" << cols << " row " << i;
        EXPECT_NEAR(z[static_cast<std::size_t>(i)], expected * ei, tolerance(magnitude))
            << rows << "×" << cols << " row " << i;
        expected_sum += expected * ei;
      }
      EXPECT_NEAR(sum, expected_sum, 1e-12 * (1.0 + std::abs(expected_sum)));
    }
  }
}

// Batched, each vector gets the bits it gets alone, whatever shares its pass (counts past every
// batch width, rows hitting every register split): what lets forward–backward run sequences in
// any grouping.
TEST(SimdKernels, MatvecBatchIsBitIdenticalToOneVectorAtATime) {
  std::mt19937_64 rng(9);
  for (const Index rows : {8, 16, 64, 208}) {
    for (const Index cols : {1, 7, 200}) {
      const Index ld = rows + 8;
      const std::vector<double> M = random_values(static_cast<std::size_t>(ld * cols), rng);
      for (const Index count : {1, 2, 3, 4, 5, 9}) {
        std::vector<std::vector<double>> xs, es, ys(static_cast<std::size_t>(count)),
            zs(static_cast<std::size_t>(count));
        std::vector<const double*> x, e;
        std::vector<double*> y, z;
        for (Index b = 0; b < count; ++b) {
          xs.push_back(random_values(static_cast<std::size_t>(cols), rng));
          es.push_back(random_values(static_cast<std::size_t>(rows), rng, 0.0, 1.0));
          ys[static_cast<std::size_t>(b)].assign(static_cast<std::size_t>(rows), -1.0);
          zs[static_cast<std::size_t>(b)].assign(static_cast<std::size_t>(rows), -1.0);
        }
        for (Index b = 0; b < count; ++b) {
          x.push_back(xs[static_cast<std::size_t>(b)].data());
          e.push_back(es[static_cast<std::size_t>(b)].data());
          y.push_back(ys[static_cast<std::size_t>(b)].data());
          z.push_back(zs[static_cast<std::size_t>(b)].data());
        }
        std::vector<double> sums(static_cast<std::size_t>(count));
        matvec_batch(M.data(), rows, cols, ld, count, x.data(), nullptr, y.data(), nullptr);
        matvec_batch(M.data(), rows, cols, ld, count, x.data(), e.data(), z.data(), sums.data());
        for (Index b = 0; b < count; ++b) {
          const std::size_t k = static_cast<std::size_t>(b);
          std::vector<double> alone(static_cast<std::size_t>(rows)), alone_e(alone.size());
          matvec(M.data(), rows, cols, ld, x[k], alone.data());
          const double sum = matvec_times(M.data(), rows, cols, ld, x[k], e[k], alone_e.data());
          EXPECT_EQ(ys[k], alone) << rows << "×" << cols << " count " << count << " vector " << b;
          EXPECT_EQ(zs[k], alone_e) << rows << "×" << cols << " count " << count << " vector " << b;
          EXPECT_EQ(sums[k], sum) << rows << "×" << cols << " count " << count << " vector " << b;
        }
      }
    }
  }
}

TEST(SimdKernels, OuterAccumulateMatchesPlainLoopsAndIgnoresTheColumnSplit) {
  std::mt19937_64 rng(11);
  for (const Index rows : {8, 40, 64}) {
    for (const Index cols : {1, 2, 3, 5, 9}) {
      for (const Index frames : {1, 31, 32, 33, 70}) {
        for (const bool frames_contiguous : {false, true}) {
          const std::vector<double> X = random_values(static_cast<std::size_t>(rows * frames), rng);
          const std::vector<double> Y = random_values(static_cast<std::size_t>(cols * frames), rng);
          // Y(j, t) either column-major cols × frames or frames × cols (as γ is stored).
          const Index y_row = frames_contiguous ? frames : 1;
          const Index y_frame = frames_contiguous ? 1 : cols;
          std::vector<double> C = random_values(static_cast<std::size_t>(rows * cols), rng);
          const std::vector<double> start = C;
          outer_accumulate(X.data(), rows, Y.data(), y_row, y_frame, rows, cols, frames, C.data(),
                           rows);
          for (Index j = 0; j < cols; ++j) {
            for (Index i = 0; i < rows; ++i) {
              double expected = start[static_cast<std::size_t>(i + j * rows)];
              for (Index t = 0; t < frames; ++t) {
                expected += X[static_cast<std::size_t>(i + t * rows)] *
                            Y[static_cast<std::size_t>(j * y_row + t * y_frame)];
              }
              EXPECT_NEAR(C[static_cast<std::size_t>(i + j * rows)], expected,
                          tolerance(static_cast<double>(frames)));
            }
          }
          // Column by column gives the same bits: what lets callers split states over threads.
          std::vector<double> D = start;
          for (Index j = 0; j < cols; ++j) {
            outer_accumulate(X.data(), rows, Y.data() + j * y_row, y_row, y_frame, rows, 1, frames,
                             D.data() + j * rows, rows);
          }
          EXPECT_EQ(C, D) << rows << " " << cols << " " << frames;
        }
      }
    }
  }
}

TEST(SimdKernels, WhitenedLogDensityMatchesPlainLoops) {
  std::mt19937_64 rng(13);
  for (const Index d : {1, 3, 7}) {
    for (const Index count : {1, 3, 4, 23, 24, 25, 53, 100}) {
      for (const bool diagonal : {false, true}) {
        const Index ld = count + 3;
        const std::vector<double> frames =
            random_values(static_cast<std::size_t>(ld * d), rng, -3.0, 3.0);
        std::vector<double> W = random_values(static_cast<std::size_t>(d * d), rng);
        for (Index k = 0; k < d; ++k) {
          for (Index m = k + 1; m < d; ++m)
            W[static_cast<std::size_t>(k * d + m)] = 99.0;  // unread
          if (diagonal) {
            for (Index m = 0; m < k; ++m) W[static_cast<std::size_t>(k * d + m)] = 99.0;
          }
        }
        const std::vector<double> c = random_values(static_cast<std::size_t>(d), rng);
        const double log_norm = -1.25;
        std::vector<double> out(static_cast<std::size_t>(count));
        whitened_log_density(frames.data(), count, ld, d, W.data(), c.data(), log_norm, diagonal,
                             out.data());
        for (Index t = 0; t < count; ++t) {
          double squared = 0.0;
          for (Index k = 0; k < d; ++k) {
            double z = -c[static_cast<std::size_t>(k)];
            for (Index m = diagonal ? k : 0; m <= k; ++m) {
              z += W[static_cast<std::size_t>(k * d + m)] *
                   frames[static_cast<std::size_t>(t + m * ld)];
            }
            squared += z * z;
          }
          EXPECT_NEAR(out[static_cast<std::size_t>(t)], log_norm - 0.5 * squared,
                      tolerance(squared))
              << "d " << d << " count " << count << " frame " << t;
        }
      }
    }
  }
}

TEST(SimdKernels, ExpShiftedTransposedMatchesStdExp) {
  std::mt19937_64 rng(17);
  for (const Index rows : {1, 3, 4, 9}) {
    for (const Index cols : {1, 4, 6}) {
      const Index ld_out = cols + 2;
      std::vector<double> in =
          random_values(static_cast<std::size_t>(rows * cols), rng, -40.0, 0.0);
      in[0] = -std::numeric_limits<double>::infinity();  // an impossible state gives exactly 0
      if (in.size() > 1) in[1] = -750.0;                 // below the normal range: 0
      const std::vector<double> shift =
          random_values(static_cast<std::size_t>(rows), rng, -5.0, 0.0);
      std::vector<double> out(static_cast<std::size_t>(ld_out * rows), -1.0);
      exp_shifted_transposed(in.data(), rows, cols, rows, shift.data(), out.data(), ld_out);
      for (Index t = 0; t < rows; ++t) {
        for (Index j = 0; j < cols; ++j) {
          const double x =
              in[static_cast<std::size_t>(t + j * rows)] - shift[static_cast<std::size_t>(t)];
          const double got = out[static_cast<std::size_t>(j + t * ld_out)];
          if (x < -708.0) {
            EXPECT_EQ(got, 0.0);
          } else {
            // Cephes' exp is good to about 1 ulp; 4 ulps of margin.
            EXPECT_NEAR(got, std::exp(x),
                        4.0 * std::numeric_limits<double>::epsilon() * std::exp(x))
                << "x " << x;
          }
        }
      }
    }
  }
}

TEST(SimdKernels, RowMaxAndTransposeAreExact) {
  std::mt19937_64 rng(19);
  for (const Index rows : {1, 7, 8, 9, 21}) {
    for (const Index cols : {1, 3, 4, 10}) {
      const Index ld = rows + 1;
      const std::vector<double> in = random_values(static_cast<std::size_t>(ld * cols), rng);
      std::vector<double> maxima(static_cast<std::size_t>(rows));
      row_max(in.data(), rows, cols, ld, maxima.data());
      std::vector<double> out(static_cast<std::size_t>((cols + 2) * rows));
      transpose(in.data(), rows, cols, ld, out.data(), cols + 2);
      for (Index r = 0; r < rows; ++r) {
        double expected = in[static_cast<std::size_t>(r)];
        for (Index c = 0; c < cols; ++c) {
          expected = std::max(expected, in[static_cast<std::size_t>(r + c * ld)]);
          EXPECT_EQ(out[static_cast<std::size_t>(c + r * (cols + 2))],
                    in[static_cast<std::size_t>(r + c * ld)]);
        }
        EXPECT_EQ(maxima[static_cast<std::size_t>(r)], expected);
      }
    }
  }
}

}  // namespace
}  // namespace duet::simd
