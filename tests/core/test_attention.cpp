#include <catch2/catch.hpp>
#include <cmath>

#include "core/kernels_attention.h"
#include "core/ops.h"
#include "grad_helpers.h"

using namespace rag6d;
using Catch::Contains;
using test::constant;
using test::leaf;
using test::max_diff;
using Inputs = std::vector<Tensor>;

namespace {

// softmax(q k^T scale) v with the composite ops: the full score matrix, differentiable.
Tensor naive_attention(const Tensor& q, const Tensor& k, const Tensor& v, double scale) {
  return matmul(softmax(matmul(q, k.transpose(-1, -2)) * scale, -1), v);
}

HeadsView<const double> view_of(const Tensor& t) {
  return {t.data<double>(), t.strides()[0], t.strides()[1], t.strides()[2]};
}

}  // namespace

TEST_CASE("attention matches softmax(q k^T) v over several tiles, Lq != Lk") {
  // 150 queries and 300 keys span 2 query tiles and 2 key tiles (ragged) at the default tile sizes.
  static_assert(AttentionTiles{}.q < 150 && AttentionTiles{}.k < 300);
  const Tensor q = constant({2, 3, 150, 8}, 1), k = constant({2, 3, 300, 8}, 2), v = constant({2, 3, 300, 8}, 3);
  const double scale = 1 / std::sqrt(8.0);
  CHECK(max_diff(scaled_dot_product_attention(q, k, v), naive_attention(q, k, v, scale)) < 1e-12);
  CHECK(max_diff(scaled_dot_product_attention(q, k, v, 0.7), naive_attention(q, k, v, 0.7)) < 1e-12);
  // float32 agrees with the float64 result.
  const Tensor out32 = scaled_dot_product_attention(q.to(DType::F32), k.to(DType::F32), v.to(DType::F32));
  CHECK(out32.dtype() == DType::F32);
  CHECK(max_diff(out32.to(DType::F64), naive_attention(q, k, v, scale)) < 1e-5);
  // Large scores (a sharply peaked softmax) stay finite and exact.
  const Tensor q_big = (q * 40).detach();
  CHECK(max_diff(scaled_dot_product_attention(q_big, k, v), naive_attention(q_big, k, v, scale)) < 1e-10);
}

TEST_CASE("attention kernels with tiny tiles match the naive forward and autograd backward") {
  const AttentionShape s{2, 2, 11, 13, 4};
  const double scale = 0.4;
  Tensor q = leaf({2, 2, 11, 4}, 1), k = leaf({2, 2, 13, 4}, 2), v = leaf({2, 2, 13, 4}, 3);
  const Tensor dout = constant({2, 2, 11, 4}, 4);
  const Tensor ref = naive_attention(q, k, v, scale);
  ref.backward(dout);
  for (AttentionTiles tiles : {AttentionTiles{3, 5}, AttentionTiles{1, 1}, AttentionTiles{16, 4}}) {
    INFO("tiles " << tiles.q << " x " << tiles.k);
    Tensor out = zeros(q.shape(), DType::F64), lse = zeros({2, 2, 11}, DType::F64);
    attention_forward<double>(out.data<double>(), lse.data<double>(), view_of(q), view_of(k), view_of(v), s, scale,
                              tiles);
    CHECK(max_diff(out, ref.detach()) < 1e-12);
    CHECK(max_diff(lse, logsumexp(matmul(q, k.transpose(-1, -2)).detach() * scale, {-1})) < 1e-12);
    Tensor dq = zeros(q.shape(), DType::F64), dk = zeros(k.shape(), DType::F64), dv = zeros(v.shape(), DType::F64);
    attention_backward<double>(dq.data<double>(), dk.data<double>(), dv.data<double>(), view_of(dout),
                               out.data<double>(), lse.data<double>(), view_of(q), view_of(k), view_of(v), s, scale,
                               tiles);
    CHECK(max_diff(dq, q.grad()) < 1e-12);
    CHECK(max_diff(dk, k.grad()) < 1e-12);
    CHECK(max_diff(dv, v.grad()) < 1e-12);
  }
}

TEST_CASE("gradcheck: scaled_dot_product_attention") {
  SECTION("one tile, Lq != Lk") {
    CHECK_GRADS([](const Inputs& in) { return scaled_dot_product_attention(in[0], in[1], in[2]); },
                {leaf({1, 2, 5, 3}, 1), leaf({1, 2, 7, 3}, 2), leaf({1, 2, 7, 3}, 3)});
  }
  // At the default tile sizes: 150 queries make 2 query tiles, 300 keys 2 key tiles. The other
  // length stays small to keep the number of function evaluations low.
  SECTION("several query tiles, explicit scale") {
    CHECK_GRADS([](const Inputs& in) { return scaled_dot_product_attention(in[0], in[1], in[2], 0.3); },
                {leaf({1, 1, 150, 2}, 4), leaf({1, 1, 5, 2}, 5), leaf({1, 1, 5, 2}, 6)});
  }
  SECTION("several key tiles") {
    CHECK_GRADS([](const Inputs& in) { return scaled_dot_product_attention(in[0], in[1], in[2]); },
                {leaf({1, 1, 4, 2}, 4), leaf({1, 1, 300, 2}, 5), leaf({1, 1, 300, 2}, 6)});
  }
  SECTION("non-contiguous inputs: q from (B, L, H, D), k transposed, v sliced") {
    CHECK_GRADS(
        [](const Inputs& in) {
          return scaled_dot_product_attention(in[0].permute({0, 2, 1, 3}), in[1].transpose(2, 3), in[2].slice(3, 1, 4));
        },
        {leaf({2, 4, 3, 3}, 7), leaf({2, 3, 3, 6}, 8), leaf({2, 3, 6, 5}, 9)});
  }
  SECTION("only some inputs require grad") {
    const Tensor k = constant({1, 1, 4, 2}, 10);
    CHECK_GRADS([&](const Inputs& in) { return scaled_dot_product_attention(in[0], k, in[1]); },
                {leaf({1, 1, 3, 2}, 11), leaf({1, 1, 4, 2}, 12)});
  }
}

TEST_CASE("attention rejects bad shapes naming them") {
  const Tensor q = zeros({1, 2, 3, 4}), k = zeros({1, 2, 5, 4});
  REQUIRE_THROWS_WITH(scaled_dot_product_attention(zeros({2, 3, 4}), k, k),
                      Contains("scaled_dot_product_attention") && Contains("[2, 3, 4]"));
  REQUIRE_THROWS_WITH(scaled_dot_product_attention(q, zeros({1, 2, 5, 3}), zeros({1, 2, 5, 3})),
                      Contains("k [1, 2, 5, 3]"));
  REQUIRE_THROWS_WITH(scaled_dot_product_attention(q, k, zeros({1, 2, 6, 4})), Contains("v [1, 2, 6, 4]"));
  REQUIRE_THROWS_WITH(scaled_dot_product_attention(q, zeros({1, 2, 0, 4}), zeros({1, 2, 0, 4})), Contains("no keys"));
  REQUIRE_THROWS_WITH(scaled_dot_product_attention(q, k, zeros({1, 2, 5, 4}, DType::F64)), Contains("dtypes differ"));
}
