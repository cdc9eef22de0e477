#include "core/sgemm.h"

#include <immintrin.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <utility>
#include <vector>

#include "core/parallel.h"

namespace rag6d {

namespace {

// ---- SIMD vectors of W floats, and the micro-tile height MR that fits the register file
// (MR x 2 accumulators + 2 B vectors + 1 broadcast A value).
#if defined(__AVX512F__)
constexpr int W = 16, MR = 12;
using Vec = __m512;
inline Vec vzero() { return _mm512_setzero_ps(); }
inline Vec vload(const float* p) { return _mm512_loadu_ps(p); }
inline void vstore(float* p, Vec v) { _mm512_storeu_ps(p, v); }
inline Vec vset1(float x) { return _mm512_set1_ps(x); }
inline Vec vfma(Vec a, Vec b, Vec c) { return _mm512_fmadd_ps(a, b, c); }
inline Vec vmul(Vec a, Vec b) { return _mm512_mul_ps(a, b); }
inline Vec vadd(Vec a, Vec b) { return _mm512_add_ps(a, b); }
#elif defined(__AVX2__) && defined(__FMA__)
constexpr int W = 8, MR = 6;
using Vec = __m256;
inline Vec vzero() { return _mm256_setzero_ps(); }
inline Vec vload(const float* p) { return _mm256_loadu_ps(p); }
inline void vstore(float* p, Vec v) { _mm256_storeu_ps(p, v); }
inline Vec vset1(float x) { return _mm256_set1_ps(x); }
inline Vec vfma(Vec a, Vec b, Vec c) { return _mm256_fmadd_ps(a, b, c); }
inline Vec vmul(Vec a, Vec b) { return _mm256_mul_ps(a, b); }
inline Vec vadd(Vec a, Vec b) { return _mm256_add_ps(a, b); }
#else  // portable build: 4-wide vectors the compiler maps to SSE
constexpr int W = 4, MR = 4;
typedef float Vec __attribute__((vector_size(16)));
inline Vec vzero() { return Vec{0, 0, 0, 0}; }
inline Vec vload(const float* p) { return Vec{p[0], p[1], p[2], p[3]}; }
inline void vstore(float* p, Vec v) { std::memcpy(p, &v, sizeof(v)); }  // clang allows no &v[0] of a vector
inline Vec vset1(float x) { return Vec{x, x, x, x}; }
inline Vec vfma(Vec a, Vec b, Vec c) { return a * b + c; }
inline Vec vmul(Vec a, Vec b) { return a * b; }
inline Vec vadd(Vec a, Vec b) { return a + b; }
#endif
constexpr int NR = 2 * W;

// Blocking: a packed B sliver (KC x NR) stays in L1, a packed A block (MC x KC) in L2.
constexpr int64_t KC = 256;
constexpr int64_t MC = 40 * MR;
constexpr int64_t NC = 4096;
// Below this many multiply-adds a product runs on the calling thread only.
constexpr int64_t kParallelMacs = int64_t(1) << 21;

// How a micro-kernel stores its product P: C = alpha P + beta C (beta = 0 never reads C), plus
// row_bias[i] on row i and col_bias[j] on column j where given (the sliver's own entries).
struct Store {
  float alpha, beta;
  const float* row_bias;
  const float* col_bias;
};

// ---- the micro-kernel: C (R x cols) = Ap Bp stored as `st` says, Ap a sliver of kc x MR values
// (R used), Bp one of kc x NR values (V vectors used), cols <= V * W.
template <int R, int V>
void micro_kernel(int64_t kc, const float* Ap, const float* Bp, float* C, int64_t ldc, const Store& st, int64_t cols) {
  Vec acc[R][V];
#pragma GCC unroll 16
  for (int i = 0; i < R; ++i)
#pragma GCC unroll 2
    for (int v = 0; v < V; ++v) acc[i][v] = vzero();
  for (int64_t k = 0; k < kc; ++k, Ap += MR, Bp += NR) {
    Vec b[V];
#pragma GCC unroll 2
    for (int v = 0; v < V; ++v) b[v] = vload(Bp + v * W);
#pragma GCC unroll 16
    for (int i = 0; i < R; ++i) {
      const Vec a = vset1(Ap[i]);
#pragma GCC unroll 2
      for (int v = 0; v < V; ++v) acc[i][v] = vfma(a, b[v], acc[i][v]);
    }
  }
  const Vec va = vset1(st.alpha), vb = vset1(st.beta);
  if (cols == V * W) {
    Vec col_bias[V];
#pragma GCC unroll 2
    for (int v = 0; v < V; ++v) col_bias[v] = st.col_bias ? vload(st.col_bias + v * W) : vzero();
#pragma GCC unroll 16
    for (int i = 0; i < R; ++i) {
      const Vec row_bias = st.row_bias ? vset1(st.row_bias[i]) : vzero();
#pragma GCC unroll 2
      for (int v = 0; v < V; ++v) {
        float* c = C + i * ldc + v * W;
        Vec x = vfma(va, acc[i][v], vadd(col_bias[v], row_bias));
        if (st.beta != 0.0f) x = vfma(vb, vload(c), x);
        vstore(c, x);
      }
    }
    return;
  }
  alignas(64) float row[V * W];
  for (int i = 0; i < R; ++i) {
    for (int v = 0; v < V; ++v) vstore(row + v * W, acc[i][v]);
    float* c = C + i * ldc;
    const float row_bias = st.row_bias ? st.row_bias[i] : 0.0f;
    for (int64_t j = 0; j < cols; ++j) {
      float x = st.alpha * row[j] + row_bias + (st.col_bias ? st.col_bias[j] : 0.0f);
      c[j] = st.beta == 0.0f ? x : x + st.beta * c[j];
    }
  }
}

using MicroKernel = void (*)(int64_t, const float*, const float*, float*, int64_t, const Store&, int64_t);

// kernels[rows - 1][vectors - 1]: one instance per edge shape.
template <int... R>
constexpr std::array<std::array<MicroKernel, 2>, MR> kernel_table(std::integer_sequence<int, R...>) {
  return {{{&micro_kernel<R + 1, 1>, &micro_kernel<R + 1, 2>}...}};
}
constexpr auto kKernels = kernel_table(std::make_integer_sequence<int, MR>{});

// ---- packing

// A row-major matrix, or the transpose of one. Its stored rows are evenly spaced (p + i * ld), or
// given one by one (rows[i]: an implicit im2col, see sgemm_rows_b).
struct Operand {
  const float* p;
  int64_t ld;
  bool trans;
  const float* const* rows = nullptr;

  const float* row(int64_t i) const { return rows ? rows[i] : p + i * ld; }
};

#if defined(__AVX512F__)
// GCC 12 reports a false -Wmaybe-uninitialized inside its unpack intrinsics (their undefined
// pass-through operand).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// Transposes the 16 x 16 matrix of rows r[0..15] in place: interleave 32-bit, then 64-bit
// elements within 128-bit lanes, then move the lanes (two lane shuffles).
inline void transpose16(Vec r[16]) {
  Vec t[16];
  for (int i = 0; i < 8; ++i) {
    t[2 * i] = _mm512_unpacklo_ps(r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm512_unpackhi_ps(r[2 * i], r[2 * i + 1]);
  }
  const auto pd = [](Vec v) { return _mm512_castps_pd(v); };
  for (int i = 0; i < 4; ++i) {  // r[4i + m], lane L: column 4L + m of rows 4i .. 4i + 3
    r[4 * i] = _mm512_castpd_ps(_mm512_unpacklo_pd(pd(t[4 * i]), pd(t[4 * i + 2])));
    r[4 * i + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(pd(t[4 * i]), pd(t[4 * i + 2])));
    r[4 * i + 2] = _mm512_castpd_ps(_mm512_unpacklo_pd(pd(t[4 * i + 1]), pd(t[4 * i + 3])));
    r[4 * i + 3] = _mm512_castpd_ps(_mm512_unpackhi_pd(pd(t[4 * i + 1]), pd(t[4 * i + 3])));
  }
  for (int m = 0; m < 4; ++m) {
    const Vec s0 = _mm512_shuffle_f32x4(r[m], r[4 + m], 0x88), s1 = _mm512_shuffle_f32x4(r[m], r[4 + m], 0xdd);
    const Vec s2 = _mm512_shuffle_f32x4(r[8 + m], r[12 + m], 0x88),
              s3 = _mm512_shuffle_f32x4(r[8 + m], r[12 + m], 0xdd);
    t[m] = _mm512_shuffle_f32x4(s0, s2, 0x88);
    t[4 + m] = _mm512_shuffle_f32x4(s1, s3, 0x88);
    t[8 + m] = _mm512_shuffle_f32x4(s0, s2, 0xdd);
    t[12 + m] = _mm512_shuffle_f32x4(s1, s3, 0xdd);
  }
  for (int i = 0; i < 16; ++i) r[i] = t[i];
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif

// Ap[k * MR + i] = op(A)(row0 + i, k0 + k) for i < rows (the kernel reads no further).
void pack_a(const Operand& a, int64_t row0, int64_t rows, int64_t k0, int64_t kc, float* Ap) {
  if (a.trans) {
#if defined(__AVX512F__)
    // One masked move per k: the memmove call of std::copy_n for 12 floats costs more than the copy
    // (2% of a training step in perf).
    const __mmask16 lanes = static_cast<__mmask16>((1u << rows) - 1);
    for (int64_t k = 0; k < kc; ++k)
      _mm512_mask_storeu_ps(Ap + k * MR, lanes, _mm512_maskz_loadu_ps(lanes, a.row(k0 + k) + row0));
#else
    for (int64_t k = 0; k < kc; ++k) std::copy_n(a.row(k0 + k) + row0, rows, Ap + k * MR);
#endif
    return;
  }
  // k outer: the rows are read as `rows` sequential streams, which the prefetchers follow.
  std::array<const float*, MR> src;
  for (int64_t i = 0; i < rows; ++i) src[i] = a.row(row0 + i) + k0;
  int64_t k = 0;
#if defined(__AVX512F__)
  // 16 values of each row transposed in registers (zero rows complete the 16 x 16 block), rather
  // than gathered one float at a time. The weights of a convolution are packed this way on every
  // call.
  for (; k + W <= kc; k += W) {
    Vec block[W];
    for (int i = 0; i < rows; ++i) block[i] = vload(src[i] + k);
    for (int i = rows; i < W; ++i) block[i] = vzero();
    transpose16(block);
    for (int j = 0; j < W; ++j) _mm512_mask_storeu_ps(Ap + (k + j) * MR, (1u << MR) - 1, block[j]);
  }
#endif
  for (; k < kc; ++k)
    for (int64_t i = 0; i < rows; ++i) Ap[k * MR + i] = src[i][k];
}

// Bp[k * NR + j] = op(B)(k0 + k, col0 + j) for j < cols, zero up to NR.
void pack_b(const Operand& b, int64_t k0, int64_t kc, int64_t col0, int64_t cols, float* Bp) {
  if (b.trans) {
    std::array<const float*, NR> src;  // k outer, as in pack_a
    for (int64_t j = 0; j < cols; ++j) src[j] = b.row(col0 + j) + k0;
    int64_t k = 0;
#if defined(__AVX512F__)
    // A full sliver: 16 x 16 blocks transposed in registers rather than one float at a time.
    if (cols == NR)
      for (; k + W <= kc; k += W)
        for (int half = 0; half < 2; ++half) {
          Vec block[W];
          for (int j = 0; j < W; ++j) block[j] = vload(src[half * W + j] + k);
          transpose16(block);
          for (int i = 0; i < W; ++i) vstore(Bp + (k + i) * NR + half * W, block[i]);
        }
#endif
    for (; k < kc; ++k)
      for (int64_t j = 0; j < cols; ++j) Bp[k * NR + j] = src[j][k];
  } else {
    for (int64_t k = 0; k < kc; ++k) std::copy_n(b.row(k0 + k) + col0, cols, Bp + k * NR);
  }
  if (cols < NR)
    for (int64_t k = 0; k < kc; ++k) std::fill(Bp + k * NR + cols, Bp + (k + 1) * NR, 0.0f);
}

// ---- the blocked driver

int64_t slivers(int64_t n, int64_t width) { return (n + width - 1) / width; }

// The panel op(B)(k0 .. k0 + kc, col0 .. col0 + cols), sliver s at Bp + s * kc * NR. The full
// slivers of a non-transposed B are packed eight at a time, k outer: each stored row is then read
// in runs of 8 * NR floats, which the prefetchers follow, rather than NR floats per row per sliver
// (with rows far apart, as in a wide B or an im2col, that made packing 30% of a 64 x 8192 x 576
// product; 8 measured best of 1-32).
void pack_b_panel(const Operand& b, int64_t k0, int64_t kc, int64_t col0, int64_t cols, float* Bp) {
  constexpr int64_t kGroup = 8;
  const int64_t full = b.trans ? 0 : cols / NR;
  for (int64_t s0 = 0; s0 < full; s0 += kGroup) {
    const int64_t s1 = std::min(full, s0 + kGroup);
    for (int64_t k = 0; k < kc; ++k) {
      const float* src = b.row(k0 + k) + col0 + s0 * NR;
      for (int64_t s = s0; s < s1; ++s, src += NR) {  // two vector moves: a memmove call costs more
        float* dst = Bp + (s * kc + k) * NR;
        vstore(dst, vload(src));
        vstore(dst + W, vload(src + W));
      }
    }
  }
  for (int64_t s = full; s < slivers(cols, NR); ++s)
    pack_b(b, k0, kc, col0 + s * NR, std::min<int64_t>(NR, cols - s * NR), Bp + s * kc * NR);
}

struct Problem {
  int64_t M, N, K;
  float alpha;
  Operand a, b;
  float beta;
  float* C;
  int64_t ldc;
  const float* row_bias = nullptr;  // (M), added to C's rows
  const float* col_bias = nullptr;  // (N), added to C's columns
  const float* packed_a = nullptr;  // op(A) packed by sgemm_pack_a, instead of a
};

// Floats per K row of op(A) packed whole: the MC blocks' slivers, MR slots each.
int64_t packed_rows(int64_t M) { return M / MC * MC + slivers(M % MC, MR) * MR; }

// Where the packed A block of rows [block, block + MC) for the K block at pc (kc deep) starts: K
// blocks one after another, each holding its M blocks in order (sgemm_pack_a's layout).
int64_t packed_block_offset(int64_t M, int64_t pc, int64_t kc, int64_t block) {
  return pc * packed_rows(M) + block / MC * MC * kc;
}

// Near-equal slivers: a 64-row block runs six of 10-11 rows rather than five of 12 and one of 4,
// whose kernel costs most of a full one. The first row of sliver s of the block of `rows` rows.
int64_t sliver_row(int64_t block, int64_t rows, int64_t s) { return block + rows * s / slivers(rows, MR); }

// C[row0, row_end) x [col0, col0 + cols), cols <= NC, on the calling thread: for every K block,
// packs its B panel once into the thread's buffer, then for each MC block of rows packs that A
// block and multiplies them sliver by sliver. Tasks write disjoint parts of C, so they need no
// synchronisation, and each element of C sums its K blocks in the same order whichever thread
// runs it.
void run_column_group(const Problem& p, int64_t row0, int64_t row_end, int64_t col0, int64_t cols) {
  thread_local std::vector<float> a_buffer, b_buffer;  // grown once, reused by later products
  const int64_t kc_max = std::min(KC, p.K), block_rows = std::min(MC, row_end - row0);
  const size_t a_size = p.packed_a ? 0 : kc_max * slivers(block_rows, MR) * MR;
  const size_t b_size = kc_max * slivers(cols, NR) * NR;
  if (a_buffer.size() < a_size) a_buffer.resize(a_size);
  if (b_buffer.size() < b_size) b_buffer.resize(b_size);
  float *Ap = a_buffer.data(), *Bp = b_buffer.data();
  const int64_t b_count = slivers(cols, NR);
  for (int64_t pc = 0; pc < p.K; pc += KC) {
    const int64_t kc = std::min(KC, p.K - pc);
    // The first K block stores alpha A B + beta C + the biases; later ones add to it.
    const bool first = pc == 0;
    pack_b_panel(p.b, pc, kc, col0, cols, Bp);
    for (int64_t block = row0; block < row_end; block += MC) {
      const int64_t rows = std::min(MC, row_end - block), a_count = slivers(rows, MR);
      const auto row_of = [&](int64_t s) { return sliver_row(block, rows, s); };
      const float* A = Ap;
      if (p.packed_a)
        A = p.packed_a + packed_block_offset(p.M, pc, kc, block);
      else
        for (int64_t s = 0; s < a_count; ++s)
          pack_a(p.a, row_of(s), row_of(s + 1) - row_of(s), pc, kc, Ap + s * kc * MR);
      // B-sliver-major, so that one B sliver stays in L1 while the A block streams from L2.
      for (int64_t jr = 0; jr < b_count; ++jr)
        for (int64_t ir = 0; ir < a_count; ++ir) {
          const int64_t i0 = row_of(ir), r = row_of(ir + 1) - i0;
          const int64_t j0 = col0 + jr * NR, c = std::min<int64_t>(NR, cols - jr * NR);
          const Store st{p.alpha, first ? p.beta : 1.0f, first && p.row_bias ? p.row_bias + i0 : nullptr,
                         first && p.col_bias ? p.col_bias + j0 : nullptr};
          kKernels[r - 1][c > W](kc, A + ir * kc * MR, Bp + jr * kc * NR, p.C + i0 * p.ldc + j0, p.ldc, st, c);
        }
    }
  }
}

// C[row0, row_end) x [col0, col_end) on the calling thread, in column groups of at most NC.
void run_range(const Problem& p, int64_t row0, int64_t row_end, int64_t col0, int64_t col_end) {
  for (int64_t c = col0; c < col_end; c += NC) run_column_group(p, row0, row_end, c, std::min(NC, col_end - c));
}

// How a parallel product cuts C: `rows` equal stripes of whole MR slivers times `cols` equal
// groups of whole NR slivers, one task each.
struct Grid {
  int64_t rows, cols;
};

// Of the grids of up to four tasks per thread, the one whose slowest thread costs least: its
// tasks' multiply-adds plus their packing, since every task packs its own A stripe and B group (a
// packed float costs about as much as kPackCost multiply-adds). Cutting rows repacks B, cutting
// columns repacks A, so this mostly picks one task per thread, cut along the long side. Measured on
// the 2-vCPU AMD VM against four tasks per thread (which let a fast thread take a slow one's
// work): one per thread was as fast or faster on every shape tried (1024^3 6.7 -> 6.2 ms,
// 1024 x 1024 x 64 0.52 -> 0.39 ms).
Grid choose_grid(const Problem& p, int threads) {
  constexpr int64_t kPackCost = 16;
  const int64_t most = 4 * int64_t(threads), row_slivers = slivers(p.M, MR), col_slivers = slivers(p.N, NR);
  Grid best{1, 1};
  int64_t best_cost = -1;
  for (int64_t rows = 1; rows <= std::min(most, row_slivers); ++rows)
    for (int64_t cols = 1; cols <= std::min(col_slivers, most / rows); ++cols) {
      const int64_t task_rows = std::min(p.M, slivers(row_slivers, rows) * MR);
      const int64_t task_cols = std::min(p.N, slivers(col_slivers, cols) * NR);
      const int64_t cost =
          slivers(rows * cols, threads) * (task_rows * task_cols + kPackCost * (task_rows + task_cols));
      if (best_cost < 0 || cost < best_cost) best = {rows, cols}, best_cost = cost;
    }
  return best;
}

// One thread (or inside a parallel chunk): C in one piece, so that each B panel is packed once.
// Several: a grid of tasks of near-equal size, on the thread pool.
void run_blocks(const Problem& p) {
  const int threads = num_threads();
  if (threads == 1 || p.M * p.N * p.K < kParallelMacs || in_parallel_chunk()) return run_range(p, 0, p.M, 0, p.N);
  Grid grid = choose_grid(p, threads);
  // A packed A is cut into MC blocks from row 0: its tasks share every row and split the columns.
  if (p.packed_a) grid = {1, std::min<int64_t>(slivers(p.N, NR), threads)};
  const int64_t row_slivers = slivers(p.M, MR), col_slivers = slivers(p.N, NR), tasks = grid.rows * grid.cols;
  parallel_chunks(tasks, tasks, [&](int64_t task, int64_t, int64_t) {
    const int64_t r = task / grid.cols, c = task % grid.cols;
    run_range(p, std::min(p.M, row_slivers * r / grid.rows * MR), std::min(p.M, row_slivers * (r + 1) / grid.rows * MR),
              std::min(p.N, col_slivers * c / grid.cols * NR), std::min(p.N, col_slivers * (c + 1) / grid.cols * NR));
  });
}

void store_without_product(const Problem& p) {
  for (int64_t i = 0; i < p.M; ++i) {
    float* c = p.C + i * p.ldc;
    for (int64_t j = 0; j < p.N; ++j)
      c[j] = (p.beta == 0.0f ? 0.0f : p.beta * c[j]) + (p.row_bias ? p.row_bias[i] : 0.0f) +
             (p.col_bias ? p.col_bias[j] : 0.0f);
  }
}

void run(const Problem& p) {
  if (p.M <= 0 || p.N <= 0) return;
  if (p.K <= 0 || p.alpha == 0.0f) {
    if (p.beta != 1.0f || p.row_bias || p.col_bias) store_without_product(p);
    return;
  }
  run_blocks(p);
}

}  // namespace

void sgemm(bool trans_a, bool trans_b, int64_t M, int64_t N, int64_t K, float alpha, const float* A, int64_t lda,
           const float* B, int64_t ldb, float beta, float* C, int64_t ldc, const float* row_bias,
           const float* col_bias) {
  run(Problem{M, N, K, alpha, {A, lda, trans_a}, {B, ldb, trans_b}, beta, C, ldc, row_bias, col_bias});
}

int64_t sgemm_packed_a_size(int64_t M, int64_t K) { return packed_rows(M) * K; }

void sgemm_pack_a(bool trans_a, int64_t M, int64_t K, const float* A, int64_t lda, float* packed) {
  const Operand a{A, lda, trans_a};
  for (int64_t pc = 0; pc < K; pc += KC) {
    const int64_t kc = std::min(KC, K - pc);
    for (int64_t block = 0; block < M; block += MC) {
      const int64_t rows = std::min(MC, M - block);
      float* dst = packed + packed_block_offset(M, pc, kc, block);
      for (int64_t s = 0; s < slivers(rows, MR); ++s) {
        const int64_t r0 = sliver_row(block, rows, s);
        pack_a(a, r0, sliver_row(block, rows, s + 1) - r0, pc, kc, dst + s * kc * MR);
      }
    }
  }
}

void sgemm_packed_a(int64_t M, int64_t N, int64_t K, float alpha, const float* packed_a, bool trans_b, const float* B,
                    int64_t ldb, float beta, float* C, int64_t ldc) {
  Problem p{M, N, K, alpha, {}, {B, ldb, trans_b}, beta, C, ldc};
  p.packed_a = packed_a;
  run(p);
}

void sgemm_rows_b(bool trans_a, bool trans_b, int64_t M, int64_t N, int64_t K, float alpha, const float* A, int64_t lda,
                  const float* const* b_rows, float beta, float* C, int64_t ldc, const float* row_bias,
                  const float* col_bias) {
  run(Problem{M, N, K, alpha, {A, lda, trans_a}, {nullptr, 0, trans_b, b_rows}, beta, C, ldc, row_bias, col_bias});
}

}  // namespace rag6d
