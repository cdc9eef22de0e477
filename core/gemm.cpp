#include "core/gemm.h"

#include <algorithm>
#include <vector>

#include "core/flop_counter.h"
#include "core/sgemm.h"

// GCC 12 reports false -Wmaybe-uninitialized inside Eigen's AVX-512 packet code; this TU only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <Eigen/Core>

namespace rag6d {

namespace {
template <class T>
using RowMajor = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <class T>
using ConstMap = Eigen::Map<const RowMajor<T>, Eigen::Unaligned, Eigen::OuterStride<>>;
template <class T>
using Map = Eigen::Map<RowMajor<T>, Eigen::Unaligned, Eigen::OuterStride<>>;

// op(X) viewed as a rows x cols matrix: a row-major map, or the transpose of one.
template <class T, class Fn>
void with_operand(bool trans, int64_t rows, int64_t cols, const T* X, int64_t ld, Fn&& fn) {
  if (trans)
    fn(ConstMap<T>(X, cols, rows, Eigen::OuterStride<>(ld)).transpose());
  else
    fn(ConstMap<T>(X, rows, cols, Eigen::OuterStride<>(ld)));
}

// c = alpha op(A) op(B) + beta c for K > 0.
template <class T>
void multiply_into(Map<T>& c, bool trans_a, bool trans_b, int64_t M, int64_t N, int64_t K, T alpha, const T* A,
                   int64_t lda, const T* B, int64_t ldb, T beta) {
  with_operand(trans_a, M, K, A, lda, [&](const auto& a) {
    with_operand(trans_b, K, N, B, ldb, [&](const auto& b) {
      if (beta == T(0)) {
        if (alpha == T(1))
          c.noalias() = a * b;
        else
          c.noalias() = alpha * (a * b);
      } else {
        if (beta != T(1)) c *= beta;
        c.noalias() += alpha * (a * b);
      }
    });
  });
}

}  // namespace

template <>
void gemm<float>(bool trans_a, bool trans_b, int64_t M, int64_t N, int64_t K, float alpha, const float* A, int64_t lda,
                 const float* B, int64_t ldb, float beta, float* C, int64_t ldc, GemmBias<float> bias) {
  count_flops(2 * M * N * K);
  sgemm(trans_a, trans_b, M, N, K, alpha, A, lda, B, ldb, beta, C, ldc, bias.row, bias.column);
}

// float64 (gradient checks, tests) goes through Eigen.
template <>
void gemm<double>(bool trans_a, bool trans_b, int64_t M, int64_t N, int64_t K, double alpha, const double* A,
                  int64_t lda, const double* B, int64_t ldb, double beta, double* C, int64_t ldc,
                  GemmBias<double> bias) {
  using T = double;
  count_flops(2 * M * N * K);
  Map<T> c(C, M, N, Eigen::OuterStride<>(ldc));
  if (K == 0) {
    if (beta == T(0))
      c.setZero();
    else
      c *= beta;
  } else {
    multiply_into(c, trans_a, trans_b, M, N, K, alpha, A, lda, B, ldb, beta);
  }
  if (bias.row) c.colwise() += Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, 1>>(bias.row, M);
  if (bias.column) c.rowwise() += Eigen::Map<const Eigen::Matrix<T, 1, Eigen::Dynamic>>(bias.column, N);
}

template <>
void gemm_rows_b<float>(bool trans_a, bool trans_b, int64_t M, int64_t N, int64_t K, float alpha, const float* A,
                        int64_t lda, const float* const* b_rows, float beta, float* C, int64_t ldc,
                        GemmBias<float> bias) {
  count_flops(2 * M * N * K);
  sgemm_rows_b(trans_a, trans_b, M, N, K, alpha, A, lda, b_rows, beta, C, ldc, bias.row, bias.column);
}

// float64: the rows are gathered into a dense B first (tests only, so the copy does not matter).
template <>
void gemm_rows_b<double>(bool trans_a, bool trans_b, int64_t M, int64_t N, int64_t K, double alpha, const double* A,
                         int64_t lda, const double* const* b_rows, double beta, double* C, int64_t ldc,
                         GemmBias<double> bias) {
  const int64_t rows = trans_b ? N : K, cols = trans_b ? K : N;
  std::vector<double> dense(static_cast<size_t>(rows * cols));
  for (int64_t i = 0; i < rows; ++i) std::copy_n(b_rows[i], cols, dense.data() + i * cols);
  gemm<double>(trans_a, trans_b, M, N, K, alpha, A, lda, dense.data(), cols, beta, C, ldc, bias);
}

template <>
int64_t gemm_packed_a_size<float>(int64_t M, int64_t K) {
  return sgemm_packed_a_size(M, K);
}
template <>
void pack_gemm_a<float>(bool trans_a, int64_t M, int64_t K, const float* A, int64_t lda, float* packed) {
  sgemm_pack_a(trans_a, M, K, A, lda, packed);
}
template <>
void gemm_packed_a<float>(int64_t M, int64_t N, int64_t K, float alpha, const float* packed_a, bool trans_b,
                          const float* B, int64_t ldb, float beta, float* C, int64_t ldc) {
  count_flops(2 * M * N * K);
  sgemm_packed_a(M, N, K, alpha, packed_a, trans_b, B, ldb, beta, C, ldc);
}

template <>
int64_t gemm_packed_a_size<double>(int64_t M, int64_t K) {
  return M * K;
}
template <>
void pack_gemm_a<double>(bool trans_a, int64_t M, int64_t K, const double* A, int64_t lda, double* packed) {
  with_operand(trans_a, M, K, A, lda, [&](const auto& a) { Map<double>(packed, M, K, Eigen::OuterStride<>(K)) = a; });
}
template <>
void gemm_packed_a<double>(int64_t M, int64_t N, int64_t K, double alpha, const double* packed_a, bool trans_b,
                           const double* B, int64_t ldb, double beta, double* C, int64_t ldc) {
  gemm<double>(false, trans_b, M, N, K, alpha, packed_a, K, B, ldb, beta, C, ldc);
}

}  // namespace rag6d
