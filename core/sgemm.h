#pragma once
// Internal: the float32 GEMM behind core/gemm.h, BLIS-style. op(B) is packed in panels of KC rows
// x NC columns (slivers of NR columns), op(A) in blocks of MC rows x KC (slivers of MR rows), and
// a register-blocked MR x NR micro-kernel (two SIMD vectors wide) multiplies one sliver pair with
// the accumulators in registers. Edge slivers run a micro-kernel instance of exactly their size,
// so a thin product (M = 1, N = 3) does no padded work. Packing buffers are per calling thread and
// reused, so steady-state calls do not allocate. Large products are cut into a grid of near-equal
// tasks (row stripes x column groups of C) run on the thread pool (core/parallel.h); small ones,
// and calls from inside a parallel chunk, run on the calling thread in one piece, because handing
// work over costs more than they do.
#include <cstdint>

namespace rag6d {

void sgemm(bool trans_a, bool trans_b, int64_t M, int64_t N, int64_t K, float alpha, const float* A, int64_t lda,
           const float* B, int64_t ldb, float beta, float* C, int64_t ldc, const float* row_bias = nullptr,
           const float* col_bias = nullptr);

// As sgemm, with B's stored rows given one by one: b_rows[i] for i < K (i < N when trans_b).
void sgemm_rows_b(bool trans_a, bool trans_b, int64_t M, int64_t N, int64_t K, float alpha, const float* A, int64_t lda,
                  const float* const* b_rows, float beta, float* C, int64_t ldc, const float* row_bias = nullptr,
                  const float* col_bias = nullptr);

// op(A) packed once for many products with it (a convolution's transformed weights against every
// band of tiles), in the layout sgemm otherwise packs A into on every call: sgemm_packed_a_size
// floats, written by sgemm_pack_a, multiplied by sgemm_packed_a as sgemm(trans_a, ...) would.
int64_t sgemm_packed_a_size(int64_t M, int64_t K);
void sgemm_pack_a(bool trans_a, int64_t M, int64_t K, const float* A, int64_t lda, float* packed);
void sgemm_packed_a(int64_t M, int64_t N, int64_t K, float alpha, const float* packed_a, bool trans_b, const float* B,
                    int64_t ldb, float beta, float* C, int64_t ldc);

}  // namespace rag6d
