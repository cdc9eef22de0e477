// The float32 GEMM (core/sgemm.cpp) against a float64 reference: every transpose combination,
// edge slivers in M and N, several K blocks, alpha/beta, strided operands and the threaded path.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <vector>

#include "core/gemm.h"
#include "core/random.h"
#include "grad_helpers.h"

using namespace rag6d;

namespace {

struct Case {
  int64_t M, N, K;
  bool trans_a, trans_b;
  float alpha, beta;
};

std::vector<float> random_values(int64_t n, uint64_t seed) {
  Generator gen(seed);
  std::vector<float> v(n);
  for (float& x : v) x = static_cast<float>(gen.uniform(-1, 1));
  return v;
}

// Runs one case with leading dimensions 3 larger than needed and checks every element of C
// (and that the padding between rows is untouched); with_row_bias / with_col_bias add random biases.
void check_case(const Case& c, bool with_row_bias = false, bool with_col_bias = false) {
  INFO("M " << c.M << " N " << c.N << " K " << c.K << " trans " << c.trans_a << c.trans_b << " alpha " << c.alpha
            << " beta " << c.beta << " biases " << with_row_bias << with_col_bias);
  const std::vector<float> row_bias = random_values(c.M, 4), col_bias = random_values(c.N, 5);
  const int64_t a_rows = c.trans_a ? c.K : c.M, a_cols = c.trans_a ? c.M : c.K;
  const int64_t b_rows = c.trans_b ? c.N : c.K, b_cols = c.trans_b ? c.K : c.N;
  const int64_t lda = a_cols + 3, ldb = b_cols + 3, ldc = c.N + 3;
  const std::vector<float> A = random_values(a_rows * lda, 1), B = random_values(b_rows * ldb, 2);
  std::vector<float> C = random_values(c.M * ldc, 3);
  if (c.beta == 0.0f)  // beta = 0 must not read C
    for (int64_t i = 0; i < c.M; ++i) std::fill_n(C.begin() + i * ldc, c.N, std::numeric_limits<float>::quiet_NaN());
  const std::vector<float> C0 = C;
  gemm<float>(c.trans_a, c.trans_b, c.M, c.N, c.K, c.alpha, A.data(), lda, B.data(), ldb, c.beta, C.data(), ldc,
              {with_row_bias ? row_bias.data() : nullptr, with_col_bias ? col_bias.data() : nullptr});
  double worst = 0;
  for (int64_t i = 0; i < c.M; ++i) {
    for (int64_t j = 0; j < c.N; ++j) {
      double ref = 0;
      for (int64_t k = 0; k < c.K; ++k)
        ref +=
            double(c.trans_a ? A[k * lda + i] : A[i * lda + k]) * double(c.trans_b ? B[j * ldb + k] : B[k * ldb + j]);
      ref = c.alpha * ref + (c.beta == 0.0f ? 0.0 : c.beta * double(C0[i * ldc + j])) +
            (with_row_bias ? row_bias[i] : 0.0) + (with_col_bias ? col_bias[j] : 0.0);
      worst = std::max(worst, std::abs(ref - C[i * ldc + j]) / std::sqrt(double(c.K) + 1));
    }
    for (int64_t j = c.N; j < ldc; ++j) REQUIRE(C[i * ldc + j] == C0[i * ldc + j]);
  }
  CHECK(worst < 1e-5);
}

}  // namespace

TEST_CASE("float32 gemm matches a float64 reference on edge shapes and every transpose") {
  for (bool ta : {false, true})
    for (bool tb : {false, true})
      for (const Case& c : std::vector<Case>{{1, 1, 1, ta, tb, 1, 0},
                                             {1, 3, 5, ta, tb, 1, 0},
                                             {13, 17, 7, ta, tb, 1, 0},
                                             {12, 32, 16, ta, tb, 0.5f, 1},
                                             {25, 47, 300, ta, tb, 1, 0},      // two K blocks
                                             {500, 9, 20, ta, tb, -2, 0.25f},  // two M blocks
                                             {3, 4100, 2, ta, tb, 1, 1},       // two N blocks
                                             {140, 130, 129, ta, tb, 1, 0}})   // threaded
        check_case(c);
}

TEST_CASE("float32 gemm adds row and column biases as it stores C, once over several K blocks") {
  for (int biases = 1; biases < 4; ++biases)
    for (const Case& c : std::vector<Case>{{13, 17, 7, false, true, 1, 0},
                                           {25, 47, 300, true, false, 1, 0},  // two K blocks: bias added once
                                           {12, 32, 16, false, false, 0.5f, 1},
                                           {140, 130, 129, false, true, 1, 0},  // threaded
                                           {3, 5, 0, false, false, 1, 0.5f}})   // no product: beta C + biases
      check_case(c, biases & 1, biases & 2);
}

TEST_CASE("float32 gemm on one and two threads: row blocks that share a packed B panel, over K blocks") {
  test::with_one_and_two_threads([] {
    for (const Case& c : std::vector<Case>{{500, 40, 300, false, false, 1, 0},    // two row blocks, two K blocks
                                           {1100, 70, 300, true, true, 1, 0.5f},  // three row blocks
                                           {1000, 4200, 20, false, true, 1, 0},   // and two column groups
                                           // On two threads: cut into columns only (the B slivers packed
                                           // eight at a time, then an edge sliver), into rows only, and
                                           // across two NC column groups.
                                           {64, 1000, 600, false, false, 1, 0},
                                           {2000, 40, 100, true, false, 1, 0},
                                           {7, 9000, 50, false, false, 1, 0.5f}})
      check_case(c, true, true);
  });
}

TEST_CASE("float64 gemm adds row and column biases") {
  const std::vector<double> A = {1, 2, 3, 4}, B = {1, 0, 0, 1}, row = {10, 20}, col = {100, 200};
  std::vector<double> C(4, 7);
  gemm<double>(false, false, 2, 2, 2, 1.0, A.data(), 2, B.data(), 2, 0.0, C.data(), 2, {row.data(), col.data()});
  CHECK(C == std::vector<double>{111, 212, 123, 224});
  gemm<double>(false, false, 2, 2, 0, 1.0, nullptr, 2, nullptr, 2, 1.0, C.data(), 2, {nullptr, col.data()});
  CHECK(C == std::vector<double>{211, 412, 223, 424});
}

TEST_CASE("float32 gemm with K = 0 scales C by beta") {
  std::vector<float> C = {1, 2, 3, 4};
  gemm<float>(false, false, 2, 2, 0, 1.0f, nullptr, 1, nullptr, 2, 0.5f, C.data(), 2);
  CHECK(C == std::vector<float>{0.5f, 1, 1.5f, 2});
  gemm<float>(false, false, 2, 2, 0, 1.0f, nullptr, 1, nullptr, 2, 0.0f, C.data(), 2);
  CHECK(C == std::vector<float>{0, 0, 0, 0});
}

TEST_CASE("gemm_rows_b with B's rows scattered in memory equals gemm on the same B stored densely") {
  for (bool ta : {false, true})
    for (bool tb : {false, true})
      for (const Case& c :
           std::vector<Case>{{5, 7, 3, ta, tb, 1, 0}, {30, 64, 40, ta, tb, 1, 1}, {13, 100, 300, ta, tb, 2, 0}}) {
        INFO("M " << c.M << " N " << c.N << " K " << c.K << " trans " << ta << tb);
        const int64_t rows = tb ? c.N : c.K, cols = tb ? c.K : c.N;
        const std::vector<float> A = random_values(c.M * c.K, 1), B = random_values(rows * cols, 2);
        // Row i of the scattered copy lives at slot (rows - 1 - i), with a gap of 5 floats between slots.
        std::vector<float> scattered(rows * (cols + 5), std::numeric_limits<float>::quiet_NaN());
        std::vector<const float*> row_ptrs(rows);
        for (int64_t i = 0; i < rows; ++i) {
          float* slot = scattered.data() + (rows - 1 - i) * (cols + 5);
          std::copy_n(B.data() + i * cols, cols, slot);
          row_ptrs[i] = slot;
        }
        for (bool is_double : {false, true}) {
          INFO("float64 " << is_double);
          std::vector<float> dense_c(c.M * c.N, 0.5f), rows_c(c.M * c.N, 0.5f);
          const int64_t lda = ta ? c.M : c.K;
          if (!is_double) {
            gemm<float>(ta, tb, c.M, c.N, c.K, c.alpha, A.data(), lda, B.data(), cols, c.beta, dense_c.data(), c.N);
            gemm_rows_b<float>(ta, tb, c.M, c.N, c.K, c.alpha, A.data(), lda, row_ptrs.data(), c.beta, rows_c.data(),
                               c.N);
            CHECK(rows_c == dense_c);  // the same packed values, so the same arithmetic
          } else {
            const std::vector<double> A64(A.begin(), A.end()), B64(B.begin(), B.end());
            std::vector<double> scattered64(scattered.begin(), scattered.end()), dense64(c.M * c.N, 0.5),
                rows64(c.M * c.N, 0.5);
            std::vector<const double*> ptrs64(rows);
            for (int64_t i = 0; i < rows; ++i) ptrs64[i] = scattered64.data() + (row_ptrs[i] - scattered.data());
            gemm<double>(ta, tb, c.M, c.N, c.K, c.alpha, A64.data(), lda, B64.data(), cols, c.beta, dense64.data(),
                         c.N);
            gemm_rows_b<double>(ta, tb, c.M, c.N, c.K, c.alpha, A64.data(), lda, ptrs64.data(), c.beta, rows64.data(),
                                c.N);
            CHECK(rows64 == dense64);
          }
        }
      }
}

TEST_CASE("gemm_packed_a with op(A) packed once gives gemm's C, bit for bit in float32, over M, K and N blocks") {
  test::with_one_and_two_threads([] {
    for (bool ta : {false, true})
      for (bool tb : {false, true})
        for (const Case& c : std::vector<Case>{{1, 1, 1, ta, tb, 1, 0},
                                               {13, 17, 7, ta, tb, 0.5f, 1},
                                               {500, 40, 300, ta, tb, 1, 0},       // two M blocks (one partial), two K
                                               {64, 1000, 600, ta, tb, -1, 0.5f},  // threaded: column tasks
                                               {7, 9000, 50, ta, tb, 1, 0}}) {     // two NC column groups
          INFO("M " << c.M << " N " << c.N << " K " << c.K << " trans " << ta << tb);
          const int64_t lda = (ta ? c.M : c.K) + 3, ldb = (tb ? c.K : c.N) + 2;
          const std::vector<float> A = random_values((ta ? c.K : c.M) * lda, 1);
          const std::vector<float> B = random_values((tb ? c.N : c.K) * ldb, 2);
          const std::vector<float> C0 = random_values(c.M * c.N, 3);
          std::vector<float> expected = C0, packed_c = C0;
          gemm<float>(ta, tb, c.M, c.N, c.K, c.alpha, A.data(), lda, B.data(), ldb, c.beta, expected.data(), c.N);
          std::vector<float> packed(gemm_packed_a_size<float>(c.M, c.K));
          pack_gemm_a<float>(ta, c.M, c.K, A.data(), lda, packed.data());
          gemm_packed_a<float>(c.M, c.N, c.K, c.alpha, packed.data(), tb, B.data(), ldb, c.beta, packed_c.data(), c.N);
          CHECK(packed_c == expected);

          std::vector<double> Ad(A.begin(), A.end()), Bd(B.begin(), B.end()), Cd(C0.begin(), C0.end()), Pd(c.M * c.K);
          std::vector<double> expected_d = Cd;
          gemm<double>(ta, tb, c.M, c.N, c.K, c.alpha, Ad.data(), lda, Bd.data(), ldb, c.beta, expected_d.data(), c.N);
          REQUIRE(gemm_packed_a_size<double>(c.M, c.K) == c.M * c.K);
          pack_gemm_a<double>(ta, c.M, c.K, Ad.data(), lda, Pd.data());
          gemm_packed_a<double>(c.M, c.N, c.K, c.alpha, Pd.data(), tb, Bd.data(), ldb, c.beta, Cd.data(), c.N);
          double worst = 0;
          for (size_t i = 0; i < Cd.size(); ++i) worst = std::max(worst, std::abs(Cd[i] - expected_d[i]));
          CHECK(worst < 1e-12);
        }
  });
}
