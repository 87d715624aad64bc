// The vectorised kernels of simd_kernels.cpp, written once and compiled twice (AVX2/FMA with
// 4 doubles a register, AVX-512 with 8) by including this file with the macros DUET_TARGET,
// VEC, W (doubles a register), VZERO, VLOAD, VSTORE, VSET1, VFMA, VMUL, VADD and JMAX (columns
// sharing loads in outer_accumulate, limited by the register count) defined. It undefines them
// at its end, so the next instantiation starts clean.

// y[0 .. W·R) = Σ_c x(c) M(0 .. W·R, c): R accumulators held in registers over all columns.
template <int R>
DUET_TARGET void matvec_rows(const double* M, Index cols, Index ld, const double* x, double* y) {
  VEC acc[R];
  for (int r = 0; r < R; ++r) acc[r] = VZERO();
  for (Index c = 0; c < cols; ++c) {
    const VEC xc = VSET1(x[c]);
    const double* column = M + c * ld;
    for (int r = 0; r < R; ++r) acc[r] = VFMA(VLOAD(column + W * r), xc, acc[r]);
  }
  for (int r = 0; r < R; ++r) VSTORE(y + W * r, acc[r]);
}

// The same with y ∘= e, adding y's lanes into `lanes` (W doubles) for a fixed-order sum.
template <int R>
DUET_TARGET void matvec_rows_times(const double* M, Index cols, Index ld, const double* x,
                                   const double* e, double* y, double* lanes) {
  VEC acc[R];
  for (int r = 0; r < R; ++r) acc[r] = VZERO();
  for (Index c = 0; c < cols; ++c) {
    const VEC xc = VSET1(x[c]);
    const double* column = M + c * ld;
    for (int r = 0; r < R; ++r) acc[r] = VFMA(VLOAD(column + W * r), xc, acc[r]);
  }
  VEC sum = VLOAD(lanes);
  for (int r = 0; r < R; ++r) {
    const VEC v = VMUL(acc[r], VLOAD(e + W * r));
    VSTORE(y + W * r, v);
    sum = VADD(sum, v);
  }
  VSTORE(lanes, sum);
}

// Splits the rows into runs of at most 8 registers, as equal as possible, so every run keeps
// enough independent accumulators to hide the FMA latency. Returns Σ y when e is given.
DUET_TARGET double matvec_impl(const double* M, Index rows, Index cols, Index ld, const double* x,
                               const double* e, double* y) {
  double lanes[W] = {};
  const Index vectors = rows / W;
  const Index parts = (vectors + 7) / 8;
  Index begin = 0;
  for (Index p = 0; p < parts; ++p) {
    const Index size = vectors / parts + (p < vectors % parts ? 1 : 0);
    const double* block = M + W * begin;
    double* out = y + W * begin;
    if (e == nullptr) {
      switch (size) {
        case 1:
          matvec_rows<1>(block, cols, ld, x, out);
          break;
        case 2:
          matvec_rows<2>(block, cols, ld, x, out);
          break;
        case 3:
          matvec_rows<3>(block, cols, ld, x, out);
          break;
        case 4:
          matvec_rows<4>(block, cols, ld, x, out);
          break;
        case 5:
          matvec_rows<5>(block, cols, ld, x, out);
          break;
        case 6:
          matvec_rows<6>(block, cols, ld, x, out);
          break;
        case 7:
          matvec_rows<7>(block, cols, ld, x, out);
          break;
        default:
          matvec_rows<8>(block, cols, ld, x, out);
          break;
      }
    } else {
      const double* eb = e + W * begin;
      switch (size) {
        case 1:
          matvec_rows_times<1>(block, cols, ld, x, eb, out, lanes);
          break;
        case 2:
          matvec_rows_times<2>(block, cols, ld, x, eb, out, lanes);
          break;
        case 3:
          matvec_rows_times<3>(block, cols, ld, x, eb, out, lanes);
          break;
        case 4:
          matvec_rows_times<4>(block, cols, ld, x, eb, out, lanes);
          break;
        case 5:
          matvec_rows_times<5>(block, cols, ld, x, eb, out, lanes);
          break;
        case 6:
          matvec_rows_times<6>(block, cols, ld, x, eb, out, lanes);
          break;
        case 7:
          matvec_rows_times<7>(block, cols, ld, x, eb, out, lanes);
          break;
        default:
          matvec_rows_times<8>(block, cols, ld, x, eb, out, lanes);
          break;
      }
    }
    begin += size;
  }
  double sum = 0.0;
  for (int l = 0; l < W; ++l) sum += lanes[l];
  return sum;
}

// C(0 .. W·R, 0 .. J) += Σ_{t in [t0, t1)} X(·, t) Y(·, t)ᵀ; the J columns share the loads of X.
template <int R, int J>
DUET_TARGET void outer_block(const double* X, Index ldx, const double* Y, Index y_row,
                             Index y_frame, Index t0, Index t1, double* C, Index ldc) {
  VEC acc[J][R];
  for (int c = 0; c < J; ++c)
    for (int r = 0; r < R; ++r) acc[c][r] = VLOAD(C + c * ldc + W * r);
  for (Index t = t0; t < t1; ++t) {
    const double* x = X + t * ldx;
    VEC xv[R];
    for (int r = 0; r < R; ++r) xv[r] = VLOAD(x + W * r);
    for (int c = 0; c < J; ++c) {
      const VEC y = VSET1(Y[c * y_row + t * y_frame]);
      for (int r = 0; r < R; ++r) acc[c][r] = VFMA(xv[r], y, acc[c][r]);
    }
  }
  for (int c = 0; c < J; ++c)
    for (int r = 0; r < R; ++r) VSTORE(C + c * ldc + W * r, acc[c][r]);
}

template <int J>
DUET_TARGET void outer_rows(Index size, const double* X, Index ldx, const double* Y, Index y_row,
                            Index y_frame, Index t0, Index t1, double* C, Index ldc) {
  switch (size) {
    case 1:
      outer_block<1, J>(X, ldx, Y, y_row, y_frame, t0, t1, C, ldc);
      break;
    case 2:
      outer_block<2, J>(X, ldx, Y, y_row, y_frame, t0, t1, C, ldc);
      break;
    case 3:
      outer_block<3, J>(X, ldx, Y, y_row, y_frame, t0, t1, C, ldc);
      break;
    default:
      outer_block<4, J>(X, ldx, Y, y_row, y_frame, t0, t1, C, ldc);
      break;
  }
}

DUET_TARGET void outer_accumulate_impl(const double* X, Index ldx, const double* Y, Index y_row,
                                       Index y_frame, Index rows, Index cols, Index frames,
                                       double* C, Index ldc) {
  // Frames in chunks so that a chunk of X and Y stays in cache across all column groups; each
  // C(i, j) still sums t in increasing order.
  constexpr Index kChunk = 32;
  const Index vectors = rows / W;
  const Index parts = (vectors + 3) / 4;
  for (Index t0 = 0; t0 < frames; t0 += kChunk) {
    const Index t1 = std::min(frames, t0 + kChunk);
    Index begin = 0;
    for (Index p = 0; p < parts; ++p) {
      const Index size = vectors / parts + (p < vectors % parts ? 1 : 0);
      const double* x = X + W * begin;
      Index j = 0;
      for (; j + JMAX <= cols; j += JMAX) {
        outer_rows<JMAX>(size, x, ldx, Y + j * y_row, y_row, y_frame, t0, t1,
                         C + j * ldc + W * begin, ldc);
      }
      for (; j < cols; ++j) {
        outer_rows<1>(size, x, ldx, Y + j * y_row, y_row, y_frame, t0, t1, C + j * ldc + W * begin,
                      ldc);
      }
      begin += size;
    }
  }
}

// R registers (W·R frames) of whitened log-densities; R = 6 keeps 12 accumulators live.
template <int R>
DUET_TARGET void whitened_frames(const double* frames, Index ld, Index d, const double* Wt,
                                 const double* c, double log_norm, bool diagonal, double* out) {
  VEC acc[R];
  for (int r = 0; r < R; ++r) acc[r] = VZERO();
  for (Index k = 0; k < d; ++k) {
    VEC z[R];
    const VEC offset = VSET1(-c[k]);
    for (int r = 0; r < R; ++r) z[r] = offset;
    for (Index m = diagonal ? k : 0; m <= k; ++m) {
      const VEC w = VSET1(Wt[k * d + m]);
      const double* x = frames + m * ld;
      for (int r = 0; r < R; ++r) z[r] = VFMA(w, VLOAD(x + W * r), z[r]);
    }
    for (int r = 0; r < R; ++r) acc[r] = VFMA(z[r], z[r], acc[r]);
  }
  const VEC norm = VSET1(log_norm);
  const VEC half = VSET1(-0.5);
  for (int r = 0; r < R; ++r) VSTORE(out + W * r, VFMA(half, acc[r], norm));
}

DUET_TARGET void whitened_impl(const double* frames, Index count, Index ld, Index d,
                               const double* Wt, const double* c, double log_norm, bool diagonal,
                               double* out) {
  Index t = 0;
  for (; t + 6 * W <= count; t += 6 * W) {
    whitened_frames<6>(frames + t, ld, d, Wt, c, log_norm, diagonal, out + t);
  }
  for (; t + W <= count; t += W) {
    whitened_frames<1>(frames + t, ld, d, Wt, c, log_norm, diagonal, out + t);
  }
  for (; t < count; ++t) {
    double sum = 0.0;
    for (Index k = 0; k < d; ++k) {
      double z = -c[k];
      for (Index m = diagonal ? k : 0; m <= k; ++m) {
        z = __builtin_fma(Wt[k * d + m], frames[t + m * ld], z);
      }
      sum = __builtin_fma(z, z, sum);
    }
    out[t] = __builtin_fma(-0.5, sum, log_norm);
  }
}

#undef DUET_TARGET
#undef VEC
#undef W
#undef JMAX
#undef VZERO
#undef VLOAD
#undef VSTORE
#undef VSET1
#undef VFMA
#undef VMUL
#undef VADD
