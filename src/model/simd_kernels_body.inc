// The vectorised kernels of simd_kernels.cpp, written once and compiled twice (AVX2/FMA with
// 4 doubles a register, AVX-512 with 8) by including this file with the macros DUET_TARGET,
// VEC, W (doubles a register), REGS (vector registers), VZERO, VLOAD, VSTORE, VSET1, VFMA, VMUL,
// VADD, JMAX (columns sharing loads in outer_accumulate, limited by the register count) and BMAX
// (vectors sharing loads in matvec) defined. It undefines them at its end, so the next
// instantiation starts clean.

// For B vectors x_b at once: y_b[row0 .. row0 + W·R) = Σ_c x_b(c) M(0 .. W·R, c), each load of M
// serving all B. Every (row, b) has its own accumulator, summed over c in increasing order, so a
// vector gets the same bits whichever others share its pass. With e, y_b ∘= e_b and y_b's
// vectors are added in row order into lanes[b·W .. b·W + W) (the fixed-order sum).
template <int R, int B>
DUET_TARGET void matvec_rows(const double* M, Index cols, Index ld, const double* const* x,
                             const double* const* e, double* const* y, Index row0, double* lanes) {
  VEC acc[B][R];
  for (int b = 0; b < B; ++b)
    for (int r = 0; r < R; ++r) acc[b][r] = VZERO();
  const double* xs[B];
  for (int b = 0; b < B; ++b) xs[b] = x[b];
  for (Index c = 0; c < cols; ++c) {
    VEC xc[B];
    for (int b = 0; b < B; ++b) xc[b] = VSET1(xs[b][c]);
    const double* column = M + c * ld;
    for (int r = 0; r < R; ++r) {
      const VEC m = VLOAD(column + W * r);
      for (int b = 0; b < B; ++b) acc[b][r] = VFMA(m, xc[b], acc[b][r]);
    }
  }
  for (int b = 0; b < B; ++b) {
    double* out = y[b] + row0;
    if (e == nullptr) {
      for (int r = 0; r < R; ++r) VSTORE(out + W * r, acc[b][r]);
    } else {
      const double* eb = e[b] + row0;
      VEC sum = VLOAD(lanes + W * b);
      for (int r = 0; r < R; ++r) {
        const VEC v = VMUL(acc[b][r], VLOAD(eb + W * r));
        VSTORE(out + W * r, v);
        sum = VADD(sum, v);
      }
      VSTORE(lanes + W * b, sum);
    }
  }
}

using MatvecRows = void (*)(const double*, Index, Index, const double* const*, const double* const*,
                            double* const*, Index, double*);

// Row registers per pass for B vectors: as many as leave room for the B broadcasts and a load in
// the REGS vector registers, at most 8 (enough independent accumulators to hide FMA latency).
constexpr int rows_for(int B) { return std::min(8, (REGS - 3 - B) / B); }

template <int B, std::size_t... R>
constexpr std::array<MatvecRows, sizeof...(R)> matvec_table(std::index_sequence<R...>) {
  return {&matvec_rows<static_cast<int>(R) + 1, B>...};
}

template <std::size_t... B>
constexpr std::array<std::array<MatvecRows, 8>, sizeof...(B)> matvec_tables(
    std::index_sequence<B...>) {
  return {matvec_table<static_cast<int>(B) + 1>(std::make_index_sequence<8>())...};
}

// y_b = M x_b (∘ e_b) for `count` vectors, BMAX at a time; rows split into runs of at most
// rows_for(B) registers, as equal as possible. sums[b] = Σ y_b when e is given.
DUET_TARGET void matvec_impl(const double* M, Index rows, Index cols, Index ld, Index count,
                             const double* const* x, const double* const* e, double* const* y,
                             double* sums) {
  static constexpr auto kTables = matvec_tables(std::make_index_sequence<BMAX>());
  const Index vectors = rows / W;
  for (Index b0 = 0; b0 < count; b0 += BMAX) {
    const int B = static_cast<int>(std::min<Index>(BMAX, count - b0));
    const Index most = rows_for(B);
    const Index parts = (vectors + most - 1) / most;
    double lanes[BMAX * W] = {};
    Index begin = 0;
    for (Index p = 0; p < parts; ++p) {
      const Index size = vectors / parts + (p < vectors % parts ? 1 : 0);
      kTables[static_cast<std::size_t>(B - 1)][static_cast<std::size_t>(size - 1)](
          M + W * begin, cols, ld, x + b0, e == nullptr ? nullptr : e + b0, y + b0, W * begin,
          lanes);
      begin += size;
    }
    if (e != nullptr) {
      for (int b = 0; b < B; ++b) {
        double sum = 0.0;
        for (int l = 0; l < W; ++l) sum += lanes[W * b + l];
        sums[b0 + b] = sum;
      }
    }
  }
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
#undef REGS
#undef JMAX
#undef BMAX
#undef VZERO
#undef VLOAD
#undef VSTORE
#undef VSET1
#undef VFMA
#undef VMUL
#undef VADD
