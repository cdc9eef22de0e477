#pragma once
// Internal: the one GEMM entry point every kernel uses (matmul, conv im2col, attention blocks).
// C (M x N, row-major, leading dimension ldc) = alpha * op(A) op(B) + beta * C, where op(X) is X or
// X^T and each operand is row-major with the given leading dimension. float32 runs on core/sgemm
// (threaded on the pool of core/parallel.h outside a parallel chunk, single-threaded inside one);
// float64, for gradient checks, on Eigen::Map (core/gemm.cpp, so that Eigen stays out of headers).
#include <cstdint>

namespace rag6d {

// Biases added to C as the product is stored, so that they cost no pass over C of their own:
// row[i] on every value of C's row i, column[j] on every value of its column j (either may be null).
template <class T>
struct GemmBias {
  const T* row = nullptr;
  const T* column = nullptr;
};

template <class T>
void gemm(bool trans_a, bool trans_b, int64_t M, int64_t N, int64_t K, T alpha, const T* A, int64_t lda, const T* B,
          int64_t ldb, T beta, T* C, int64_t ldc, GemmBias<T> bias = {});

// As gemm, with B's stored rows given one by one: b_rows[i] for i < K (i < N when trans_b), each
// of N values (K when trans_b). The convolutions' implicit im2col, whose row for one channel and
// kernel tap is the padded image shifted by the tap (core/kernels_conv_implicit.cpp).
template <class T>
void gemm_rows_b(bool trans_a, bool trans_b, int64_t M, int64_t N, int64_t K, T alpha, const T* A, int64_t lda,
                 const T* const* b_rows, T beta, T* C, int64_t ldc, GemmBias<T> bias = {});

// op(A) packed once for many products with it (core/sgemm.h): gemm_packed_a_size<T>(M, K) values,
// written by pack_gemm_a and multiplied by gemm_packed_a as gemm(trans_a, trans_b, ...) would.
// float64 keeps op(A) as a row-major copy.
template <class T>
int64_t gemm_packed_a_size(int64_t M, int64_t K);
template <class T>
void pack_gemm_a(bool trans_a, int64_t M, int64_t K, const T* A, int64_t lda, T* packed);
template <class T>
void gemm_packed_a(int64_t M, int64_t N, int64_t K, T alpha, const T* packed_a, bool trans_b, const T* B, int64_t ldb,
                   T beta, T* C, int64_t ldc);

}  // namespace rag6d
