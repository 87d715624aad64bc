// AVX2/FMA inner loops of the HMM kernels and the Gaussian emission (docs/model.md §Speed), picked
// at run time; elsewhere the same operations through Eigen. See simd_kernels.hpp.
#include "simd_kernels.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cassert>
#include <cstdlib>
#include <cstring>
#include <utility>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define DUET_HAVE_AVX2_PATH 1
#include <immintrin.h>
#endif

namespace duet::simd {

namespace {
enum class Level { Portable, Avx2, Avx512 };

Level level() {
#ifdef DUET_HAVE_AVX2_PATH
  static const Level detected = [] {
    __builtin_cpu_init();
    if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return Level::Portable;
    // DUET_SIMD=portable|avx2 caps the level, so that tests can check every path on one machine.
    const char* cap = std::getenv("DUET_SIMD");
    if (cap != nullptr && std::strcmp(cap, "portable") == 0) return Level::Portable;
    if (cap != nullptr && std::strcmp(cap, "avx2") == 0) return Level::Avx2;
    return __builtin_cpu_supports("avx512f") ? Level::Avx512 : Level::Avx2;
  }();
  return detected;
#else
  return Level::Portable;
#endif
}
}  // namespace

bool have_avx2_fma() { return level() != Level::Portable; }

namespace {

using ConstMap = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;

#ifdef DUET_HAVE_AVX2_PATH
#define DUET_AVX2 __attribute__((target("avx2,fma")))

namespace avx2 {
#define DUET_TARGET __attribute__((target("avx2,fma")))
#define VEC __m256d
#define W 4
#define REGS 16
#define JMAX 2
#define BMAX 2
#define VZERO() _mm256_setzero_pd()
#define VLOAD(p) _mm256_loadu_pd(p)
#define VSTORE(p, v) _mm256_storeu_pd((p), (v))
#define VSET1(x) _mm256_set1_pd(x)
#define VFMA(a, b, c) _mm256_fmadd_pd((a), (b), (c))
#define VMUL(a, b) _mm256_mul_pd((a), (b))
#define VADD(a, b) _mm256_add_pd((a), (b))
#include "simd_kernels_body.inc"
}  // namespace avx2

namespace avx512 {
#define DUET_TARGET __attribute__((target("avx512f,avx2,fma")))
#define VEC __m512d
#define W 8
#define REGS 32
#define JMAX 4
#define BMAX 4
#define VZERO() _mm512_setzero_pd()
#define VLOAD(p) _mm512_loadu_pd(p)
#define VSTORE(p, v) _mm512_storeu_pd((p), (v))
#define VSET1(x) _mm512_set1_pd(x)
#define VFMA(a, b, c) _mm512_fmadd_pd((a), (b), (c))
#define VMUL(a, b) _mm512_mul_pd((a), (b))
#define VADD(a, b) _mm512_add_pd((a), (b))
#include "simd_kernels_body.inc"
}  // namespace avx512

// exp(x) for x ≤ 0 (Cephes exp.c: x = k ln 2 + r, e^r by a Padé form, times 2^k); x below −708
// gives 0.
DUET_AVX2 __m256d exp_nonpositive(__m256d x) {
  const __m256d lowest = _mm256_set1_pd(-708.0);
  const __m256d underflow = _mm256_cmp_pd(x, lowest, _CMP_LT_OQ);
  x = _mm256_max_pd(x, lowest);
  const __m256d k = _mm256_round_pd(_mm256_mul_pd(x, _mm256_set1_pd(1.4426950408889634073599)),
                                    _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m256d r = _mm256_fnmadd_pd(k, _mm256_set1_pd(6.93145751953125e-1), x);
  r = _mm256_fnmadd_pd(k, _mm256_set1_pd(1.42860682030941723212e-6), r);
  const __m256d r2 = _mm256_mul_pd(r, r);
  __m256d p = _mm256_set1_pd(1.26177193074810590878e-4);
  p = _mm256_fmadd_pd(p, r2, _mm256_set1_pd(3.02994407707441961300e-2));
  p = _mm256_fmadd_pd(p, r2, _mm256_set1_pd(9.99999999999999999910e-1));
  p = _mm256_mul_pd(p, r);
  __m256d q = _mm256_set1_pd(3.00198505138664455042e-6);
  q = _mm256_fmadd_pd(q, r2, _mm256_set1_pd(2.52448340349684104192e-3));
  q = _mm256_fmadd_pd(q, r2, _mm256_set1_pd(2.27265548208155028766e-1));
  q = _mm256_fmadd_pd(q, r2, _mm256_set1_pd(2.00000000000000000009e0));
  const __m256d e = _mm256_fmadd_pd(_mm256_set1_pd(2.0), _mm256_div_pd(p, _mm256_sub_pd(q, p)),
                                    _mm256_set1_pd(1.0));
  // 2^k for k in [−1022, 0]: the biased exponent k + 1023 in the top bits.
  const __m256i k64 = _mm256_cvtepi32_epi64(_mm256_cvtpd_epi32(k));
  const __m256i bits = _mm256_slli_epi64(_mm256_add_epi64(k64, _mm256_set1_epi64x(1023)), 52);
  const __m256d result = _mm256_mul_pd(e, _mm256_castsi256_pd(bits));
  return _mm256_andnot_pd(underflow, result);
}

// Rows r0..r3 of a 4 × 4 tile become its columns.
DUET_AVX2 void transpose4(__m256d& r0, __m256d& r1, __m256d& r2, __m256d& r3) {
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1);
  const __m256d t1 = _mm256_unpackhi_pd(r0, r1);
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3);
  const __m256d t3 = _mm256_unpackhi_pd(r2, r3);
  r0 = _mm256_permute2f128_pd(t0, t2, 0x20);
  r1 = _mm256_permute2f128_pd(t1, t3, 0x20);
  r2 = _mm256_permute2f128_pd(t0, t2, 0x31);
  r3 = _mm256_permute2f128_pd(t1, t3, 0x31);
}

// exp of one element through the vector formula, so edge elements round like the rest.
DUET_AVX2 double exp_one(double x) {
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, exp_nonpositive(_mm256_set1_pd(x)));
  return lanes[0];
}

DUET_AVX2 void exp_shifted_transposed_avx2(const double* in, Index rows, Index cols, Index ld_in,
                                           const double* shift, double* out, Index ld_out) {
  Index t = 0;
  for (; t + 4 <= rows; t += 4) {
    const __m256d s = _mm256_loadu_pd(shift + t);
    Index j = 0;
    for (; j + 4 <= cols; j += 4) {
      __m256d r0 = exp_nonpositive(_mm256_sub_pd(_mm256_loadu_pd(in + t + j * ld_in), s));
      __m256d r1 = exp_nonpositive(_mm256_sub_pd(_mm256_loadu_pd(in + t + (j + 1) * ld_in), s));
      __m256d r2 = exp_nonpositive(_mm256_sub_pd(_mm256_loadu_pd(in + t + (j + 2) * ld_in), s));
      __m256d r3 = exp_nonpositive(_mm256_sub_pd(_mm256_loadu_pd(in + t + (j + 3) * ld_in), s));
      transpose4(r0, r1, r2, r3);
      _mm256_storeu_pd(out + j + t * ld_out, r0);
      _mm256_storeu_pd(out + j + (t + 1) * ld_out, r1);
      _mm256_storeu_pd(out + j + (t + 2) * ld_out, r2);
      _mm256_storeu_pd(out + j + (t + 3) * ld_out, r3);
    }
    for (; j < cols; ++j) {
      for (Index u = t; u < t + 4; ++u) out[j + u * ld_out] = exp_one(in[u + j * ld_in] - shift[u]);
    }
  }
  for (; t < rows; ++t) {
    for (Index j = 0; j < cols; ++j) out[j + t * ld_out] = exp_one(in[t + j * ld_in] - shift[t]);
  }
}

DUET_AVX2 void row_max_avx2(const double* in, Index rows, Index cols, Index ld, double* out) {
  Index t = 0;
  for (; t + 8 <= rows; t += 8) {
    __m256d m0 = _mm256_loadu_pd(in + t);
    __m256d m1 = _mm256_loadu_pd(in + t + 4);
    for (Index j = 1; j < cols; ++j) {
      m0 = _mm256_max_pd(m0, _mm256_loadu_pd(in + t + j * ld));
      m1 = _mm256_max_pd(m1, _mm256_loadu_pd(in + t + 4 + j * ld));
    }
    _mm256_storeu_pd(out + t, m0);
    _mm256_storeu_pd(out + t + 4, m1);
  }
  for (; t < rows; ++t) {
    double m = in[t];
    for (Index j = 1; j < cols; ++j) m = std::max(m, in[t + j * ld]);
    out[t] = m;
  }
}

// 4 × 4 tile: rows r..r+3 of columns c..c+3 of `in` become rows c..c+3 of columns r..r+3 of
// `out`.
DUET_AVX2 void transpose_tile(const double* in, Index ld_in, double* out, Index ld_out, Index r,
                              Index c) {
  __m256d v0 = _mm256_loadu_pd(in + r + c * ld_in);
  __m256d v1 = _mm256_loadu_pd(in + r + (c + 1) * ld_in);
  __m256d v2 = _mm256_loadu_pd(in + r + (c + 2) * ld_in);
  __m256d v3 = _mm256_loadu_pd(in + r + (c + 3) * ld_in);
  transpose4(v0, v1, v2, v3);
  _mm256_storeu_pd(out + c + r * ld_out, v0);
  _mm256_storeu_pd(out + c + (r + 1) * ld_out, v1);
  _mm256_storeu_pd(out + c + (r + 2) * ld_out, v2);
  _mm256_storeu_pd(out + c + (r + 3) * ld_out, v3);
}

// Eight rows of `in` a pass, so each pass reads whole cache lines of its columns and writes
// eight contiguous runs of `out` (walking `out`'s rows across instead would put a long stride,
// a γ of many frames, between neighbouring writes, and those lines conflict in the cache).
DUET_AVX2 void transpose_avx2(const double* in, Index rows, Index cols, Index ld_in, double* out,
                              Index ld_out) {
  Index r = 0;
  for (; r + 8 <= rows; r += 8) {
    Index c = 0;
    for (; c + 4 <= cols; c += 4) {
      transpose_tile(in, ld_in, out, ld_out, r, c);
      transpose_tile(in, ld_in, out, ld_out, r + 4, c);
    }
    for (; c < cols; ++c) {
      for (Index u = r; u < r + 8; ++u) out[c + u * ld_out] = in[u + c * ld_in];
    }
  }
  for (; r + 4 <= rows; r += 4) {
    Index c = 0;
    for (; c + 4 <= cols; c += 4) transpose_tile(in, ld_in, out, ld_out, r, c);
    for (; c < cols; ++c) {
      for (Index u = r; u < r + 4; ++u) out[c + u * ld_out] = in[u + c * ld_in];
    }
  }
  for (; r < rows; ++r) {
    for (Index c = 0; c < cols; ++c) out[c + r * ld_out] = in[r + c * ld_in];
  }
}
#endif  // DUET_HAVE_AVX2_PATH

}  // namespace

void matvec_batch(const double* M, Index rows, Index cols, Index ld, Index count,
                  const double* const* x, const double* const* e, double* const* y, double* sums) {
  assert(rows % 8 == 0);
#ifdef DUET_HAVE_AVX2_PATH
  switch (level()) {
    case Level::Avx512:
      avx512::matvec_impl(M, rows, cols, ld, count, x, e, y, sums);
      return;
    case Level::Avx2:
      avx2::matvec_impl(M, rows, cols, ld, count, x, e, y, sums);
      return;
    case Level::Portable:
      break;
  }
#endif
  // One product a vector: Eigen's order for a matrix–vector product depends only on the sizes.
  const ConstMap matrix(M, rows, cols, Eigen::OuterStride<>(ld));
  for (Index b = 0; b < count; ++b) {
    Eigen::Map<Eigen::VectorXd> out(y[b], rows);
    out.noalias() = matrix * Eigen::Map<const Eigen::VectorXd>(x[b], cols);
    if (e != nullptr) {
      out.array() *= Eigen::Map<const Eigen::ArrayXd>(e[b], rows);
      sums[b] = out.sum();
    }
  }
}

void matvec(const double* M, Index rows, Index cols, Index ld, const double* x, double* y) {
  matvec_batch(M, rows, cols, ld, 1, &x, nullptr, &y, nullptr);
}

double matvec_times(const double* M, Index rows, Index cols, Index ld, const double* x,
                    const double* e, double* y) {
  double sum = 0.0;
  matvec_batch(M, rows, cols, ld, 1, &x, &e, &y, &sum);
  return sum;
}

void exp_shifted_transposed(const double* in, Index rows, Index cols, Index ld_in,
                            const double* shift, double* out, Index ld_out) {
#ifdef DUET_HAVE_AVX2_PATH
  if (level() != Level::Portable) {
    exp_shifted_transposed_avx2(in, rows, cols, ld_in, shift, out, ld_out);
    return;
  }
#endif
  // Exponentiate in the input's layout (contiguous, vectorised), then transpose; arguments below
  // −708 give 0 as on the vectorised paths.
  const Eigen::ArrayXXd shifted = (ConstMap(in, rows, cols, Eigen::OuterStride<>(ld_in)).colwise() -
                                   Eigen::Map<const Eigen::VectorXd>(shift, rows))
                                      .array();
  const Eigen::ArrayXXd values = (shifted < -708.0).select(0.0, shifted.exp());
  Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>(
      out, cols, rows, Eigen::OuterStride<>(ld_out)) = values.matrix().transpose();
}

void row_max(const double* in, Index rows, Index cols, Index ld, double* out) {
#ifdef DUET_HAVE_AVX2_PATH
  if (level() != Level::Portable) {
    row_max_avx2(in, rows, cols, ld, out);
    return;
  }
#endif
  Eigen::Map<Eigen::VectorXd>(out, rows) =
      ConstMap(in, rows, cols, Eigen::OuterStride<>(ld)).rowwise().maxCoeff();
}

void transpose(const double* in, Index rows, Index cols, Index ld_in, double* out, Index ld_out) {
#ifdef DUET_HAVE_AVX2_PATH
  if (level() != Level::Portable) {
    transpose_avx2(in, rows, cols, ld_in, out, ld_out);
    return;
  }
#endif
  Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>(out, cols, rows,
                                                       Eigen::OuterStride<>(ld_out)) =
      ConstMap(in, rows, cols, Eigen::OuterStride<>(ld_in)).transpose();
}

void outer_accumulate(const double* X, Index ldx, const double* Y, Index y_row, Index y_frame,
                      Index rows, Index cols, Index frames, double* C, Index ldc) {
  assert(rows % 8 == 0);
#ifdef DUET_HAVE_AVX2_PATH
  switch (level()) {
    case Level::Avx512:
      avx512::outer_accumulate_impl(X, ldx, Y, y_row, y_frame, rows, cols, frames, C, ldc);
      return;
    case Level::Avx2:
      avx2::outer_accumulate_impl(X, ldx, Y, y_row, y_frame, rows, cols, frames, C, ldc);
      return;
    case Level::Portable:
      break;
  }
#endif
  // Eigen's product sums in its own blocked order; that order depends only on the sizes, which
  // the callers never split by thread.
  using StridedMap =
      Eigen::Map<const Eigen::MatrixXd, 0, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>>;
  const StridedMap y(Y, cols, frames,
                     Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>(y_frame, y_row));
  Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>(C, rows, cols, Eigen::OuterStride<>(ldc))
      .noalias() += ConstMap(X, rows, frames, Eigen::OuterStride<>(ldx)) * y.transpose();
}

void whitened_log_density(const double* frames, Index count, Index ld, Index d, const double* W,
                          const double* c, double log_norm, bool diagonal, double* out) {
#ifdef DUET_HAVE_AVX2_PATH
  switch (level()) {
    case Level::Avx512:
      avx512::whitened_impl(frames, count, ld, d, W, c, log_norm, diagonal, out);
      return;
    case Level::Avx2:
      avx2::whitened_impl(frames, count, ld, d, W, c, log_norm, diagonal, out);
      return;
    case Level::Portable:
      break;
  }
#endif
  for (Index t = 0; t < count; ++t) {
    double sum = 0.0;
    for (Index k = 0; k < d; ++k) {
      double z = -c[k];
      for (Index m = diagonal ? k : 0; m <= k; ++m) z += W[k * d + m] * frames[t + m * ld];
      sum += z * z;
    }
    out[t] = log_norm - 0.5 * sum;
  }
}

}  // namespace duet::simd
