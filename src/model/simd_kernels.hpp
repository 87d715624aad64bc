// Private to the model stage: the dense inner loops of forward–backward, the Gaussian emission
// and its M-step (docs/model.md §Speed), written with AVX2/FMA intrinsics and chosen
// at run time, so the portable SSE2 build still runs them where the CPU has them. Callers keep an
// Eigen path for other CPUs. Plain pointers and column-major storage; no Eigen inside the AVX2
// code, because Eigen's templates compiled for another instruction set would break the ODR.
#pragma once

#include <cstddef>

namespace duet::simd {

using Index = std::ptrdiff_t;

/// True when the CPU (and OS) support AVX2 and FMA; evaluated once. Where AVX-512F is there
/// too, the kernels use 8-double registers. Either way a machine always takes the same path, so
/// results never depend on the thread count. The environment variable DUET_SIMD=portable or
/// DUET_SIMD=avx2 caps the choice (read once), so tests can run every path on one machine.
bool have_avx2_fma();

/// y = M x, M `rows` × `cols` column-major with leading dimension `ld` (≥ rows). `rows` must be
/// a multiple of 8; y must not alias x.
void matvec(const double* M, Index rows, Index cols, Index ld, const double* x, double* y);

/// The forward step of the scaled recursion: y = (M x) ∘ e with M as in matvec; returns Σ_i y_i.
double matvec_times(const double* M, Index rows, Index cols, Index ld, const double* x,
                    const double* e, double* y);

/// matvec (e null) or matvec_times (sums[b] the sum) on `count` vectors at once: y[b] = M x[b]
/// (∘ e[b]). Each y[b] is bit-identical to a call on x[b] alone, so callers may group vectors as
/// they like; grouped, every load of M serves several vectors. No y[b] may alias an x or e.
void matvec_batch(const double* M, Index rows, Index cols, Index ld, Index count,
                  const double* const* x, const double* const* e, double* const* y, double* sums);

/// out(j, t) = exp(in(t, j) − shift(t)): in is column-major rows × cols (leading dimension
/// ld_in), out column-major cols × rows (leading dimension ld_out ≥ cols), so frames become
/// columns. Arguments below −708 (where exp leaves the normal range) give 0. Accurate to about
/// 1 ulp (Cephes' Padé form, as Eigen's).
void exp_shifted_transposed(const double* in, Index rows, Index cols, Index ld_in,
                            const double* shift, double* out, Index ld_out);

/// out(r) = max_c in(r, c) for a column-major rows × cols matrix (leading dimension ld), cols ≥ 1.
void row_max(const double* in, Index rows, Index cols, Index ld, double* out);

/// out(c, r) = in(r, c): in column-major rows × cols (ld_in), out cols × rows (ld_out).
void transpose(const double* in, Index rows, Index cols, Index ld_in, double* out, Index ld_out);

/// C(i, j) += Σ_{t < frames} X(i, t) Y(j, t): X is `rows` × frames, column-major with leading
/// dimension ldx; Y(j, t) = Y[j·y_row + t·y_frame] (any strides); C is `rows` × `cols`
/// column-major (ldc). `rows` must be a multiple of 8. Each C(i, j) is summed over t in the same
/// order whichever other columns are computed with it, so splitting the columns over threads
/// never changes a result.
void outer_accumulate(const double* X, Index ldx, const double* Y, Index y_row, Index y_frame,
                      Index rows, Index cols, Index frames, double* C, Index ldc);

/// out(t) = log_norm − ½ ‖W x_t − c‖² for the `count` rows x_t of a column-major count × d
/// matrix (leading dimension ld): W is d × d lower triangular, row-major (W[k·d + m]); when
/// `diagonal`, only its diagonal is read.
void whitened_log_density(const double* frames, Index count, Index ld, Index d, const double* W,
                          const double* c, double log_norm, bool diagonal, double* out);

}  // namespace duet::simd
