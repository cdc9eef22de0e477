#include <catch2/catch.hpp>
#include <cmath>

#include "core/ops.h"
#include "grad_helpers.h"

using namespace rag6d;
using Catch::Contains;
using test::constant;
using test::leaf;
using Inputs = std::vector<Tensor>;

TEST_CASE("gradcheck: index_select, gather, scatter_add_rows with repeated indices") {
  CHECK_GRADS([](const Inputs& in) { return index_select(in[0], 1, {2, 0, 2, 3}); }, {leaf({2, 4, 3}, 1)});
  CHECK_GRADS([](const Inputs& in) { return index_select(in[0].transpose(0, 1), 0, {1, 1}); }, {leaf({3, 2}, 2)});
  CHECK_GRADS([](const Inputs& in) { return gather(in[0], 1, {0, 2, 2, 1, 0, 0}, {2, 3}); }, {leaf({2, 4}, 3)});
  CHECK_GRADS(
      [](const Inputs& in) {
        return gather(in[0].permute({1, 0}), 0, {1, 0, 1, 1}, {2, 2});
      },
      {leaf({3, 2}, 4)});
  CHECK_GRADS([](const Inputs& in) { return scatter_add_rows(in[0], {3, 0, 3}, 5); }, {leaf({3, 2, 2}, 5)});
}

TEST_CASE("indexing values") {
  const Tensor x = from_vector({0, 1, 2, 3, 4, 5}, {2, 3});
  CHECK(index_select(x, -1, {2, 0}).to_floats() == std::vector<float>{2, 0, 5, 3});
  CHECK(index_select(x, 0, {1}).shape() == Shape{1, 3});
  // out[i][j] = x[i][index[i][j]]
  CHECK(gather(x, 1, {2, 2, 0, 1}, {2, 2}).to_floats() == std::vector<float>{2, 2, 3, 4});
  // out[i][j] = x[index[i][j]][j], with a smaller index than x in dimension 1
  CHECK(gather(x, 0, {1, 0}, {1, 2}).to_floats() == std::vector<float>{3, 1});
  const Tensor rows = from_vector({1, 1, 2, 2, 5, 5}, {3, 2});
  CHECK(scatter_add_rows(rows, {2, 0, 2}, 3).to_floats() == std::vector<float>{2, 2, 0, 0, 6, 6});
}

TEST_CASE("indexing rejects out-of-range indices naming index and shape") {
  const Tensor x = zeros({2, 3});
  REQUIRE_THROWS_WITH(index_select(x, 1, {0, 3}),
                      Contains("index_select: index 3 at position 1") && Contains("dimension 1 of size 3 of [2, 3]"));
  REQUIRE_THROWS_WITH(index_select(x, 0, {-1}), Contains("index -1"));
  REQUIRE_THROWS_WITH(index_select(x, 2, {0}), Contains("index_select"));
  REQUIRE_THROWS_WITH(gather(x, 1, {0, 5}, {1, 2}), Contains("gather: index 5 at position 1"));
  REQUIRE_THROWS_WITH(gather(x, 1, {0, 1, 2}, {1, 2}), Contains("index of shape [1, 2] with 3 values"));
  REQUIRE_THROWS_WITH(gather(x, 1, {0, 0, 0}, {3, 1}), Contains("exceeds input [2, 3] in dimension 0"));
  REQUIRE_THROWS_WITH(scatter_add_rows(x, {0, 4}, 4), Contains("scatter_add_rows: index 4 at position 1"));
  REQUIRE_THROWS_WITH(scatter_add_rows(x, {0}, 4), Contains("one row per index"));
}

TEST_CASE("gradcheck: cross_entropy, l1_loss, bce_with_logits, dropout") {
  CHECK_GRADS([](const Inputs& in) { return cross_entropy(in[0], {2, 0, 4}); }, {leaf({3, 5}, 1)});
  CHECK_GRADS([](const Inputs& in) { return cross_entropy(in[0].transpose(0, 1), {1, 0}); }, {leaf({3, 2}, 2)});
  CHECK_GRADS([](const Inputs& in) { return infonce_cross_entropy(in[0], in[1]); }, {leaf({3}, 10), leaf({3, 5}, 11)});
  CHECK_GRADS([](const Inputs& in) { return infonce_cross_entropy(in[0], in[1].transpose(0, 1)); },
              {leaf({2}, 12), leaf({4, 2}, 13)});
  CHECK_GRADS([](const Inputs& in) { return l1_loss(in[0], in[1]); }, {leaf({3, 4}, 3), leaf({3, 4}, 4)});
  CHECK_GRADS([](const Inputs& in) { return bce_with_logits(in[0], in[1]); },
              {leaf({2, 5}, 5), leaf({2, 5}, 6, 0.0, 1.0)});
  CHECK_GRADS([](const Inputs& in) { return bce_with_logits(in[0].transpose(0, 1), in[1]); },
              {leaf({3, 2}, 7), test::constant({2, 3}, 8)});
  CHECK_GRADS(
      [](const Inputs& in) {
        Generator gen(42);  // the same mask on every evaluation
        return dropout(in[0], 0.4, true, gen);
      },
      {leaf({4, 6}, 9)});
}

TEST_CASE("loss values and stability") {
  // Two rows: uniform logits (loss log 3) and a confident correct row with huge logits.
  const Tensor logits = from_vector({0, 0, 0, 1000, 0, -1000}, {2, 3});
  CHECK(cross_entropy(logits, {1, 0}).item() == Approx(std::log(3.0) / 2));
  const Tensor big = from_vector({1000, -1000}, {1, 2});
  CHECK(cross_entropy(big, {1}).item() == Approx(2000));
  CHECK(cross_entropy(logits.to(DType::F64), {1, 0}).dtype() == DType::F64);
  // Cross-entropy equals -mean log_softmax at the targets.
  const Tensor x = constant({4, 7}, 3);
  const Tensor nll = neg(mean(gather(log_softmax(x, 1), 1, {0, 6, 3, 3}, {4, 1})));
  CHECK(cross_entropy(x, {0, 6, 3, 3}).item() == Approx(nll.item()).epsilon(1e-12));

  // InfoNCE equals cross_entropy of [positive, negatives] with class 0, and is stable the same way.
  const Tensor positive = constant({4}, 4), negatives = constant({4, 9}, 5);
  CHECK(infonce_cross_entropy(positive, negatives).item() ==
        Approx(cross_entropy(cat({positive.unsqueeze(1), negatives}, 1), {0, 0, 0, 0}).item()).epsilon(1e-12));
  CHECK(infonce_cross_entropy(from_vector({1000, -1000}, {2}), from_vector({0, 0, 1000, 0}, {2, 2})).item() ==
        Approx(1000));
  CHECK(l1_loss(from_vector({1, -2}, {2}), from_vector({0, 1}, {2})).item() == Approx(2));
  // BCE equals the textbook formula where that is finite, and stays finite for large logits.
  const Tensor z = from_vector({-3, 0.5, 2}, {3}, DType::F64), t = from_vector({0, 1, 0.25}, {3}, DType::F64);
  const Tensor s = sigmoid(z);
  const Tensor textbook = neg(mean(t * log(s) + (neg(t) + 1.0) * log(neg(s) + 1.0)));
  CHECK(bce_with_logits(z, t).item() == Approx(textbook.item()).epsilon(1e-12));
  CHECK(bce_with_logits(from_vector({200, -200}, {2}), from_vector({0, 1}, {2})).item() == Approx(200));
}

TEST_CASE("dropout: seeded mask, scaling, eval identity, bad p") {
  Generator gen(7);
  const Tensor x = ones({1000});
  const Tensor y = dropout(x, 0.25, true, gen);
  int zeros_seen = 0;
  for (float v : y.to_floats()) {
    CHECK((v == 0.0f || v == Approx(1 / 0.75)));
    zeros_seen += v == 0.0f;
  }
  CHECK(zeros_seen > 200);
  CHECK(zeros_seen < 300);
  Generator same(7);
  CHECK(dropout(x, 0.25, true, same).to_floats() == y.to_floats());
  CHECK(dropout(x, 0.25, false, gen).impl() == x.impl());
  CHECK(sum(dropout(x, 1.0, true, gen)).item() == 0);
  // The gradient goes through the saved mask.
  Tensor w = ones({1000}).requires_grad_();
  Generator g2(7);
  sum(dropout(w, 0.25, true, g2)).backward();
  CHECK(w.grad().to_floats() == y.to_floats());
  REQUIRE_THROWS_WITH(dropout(x, 1.5, true, gen), Contains("dropout: probability"));
}

TEST_CASE("losses reject bad arguments naming the shapes") {
  REQUIRE_THROWS_WITH(cross_entropy(zeros({2, 3}), {0}), Contains("cross_entropy") && Contains("[2, 3] and 1 targets"));
  REQUIRE_THROWS_WITH(cross_entropy(zeros({2, 3}), {0, 3}),
                      Contains("target 3 of row 1 is not a class of logits [2, 3]"));
  REQUIRE_THROWS_WITH(infonce_cross_entropy(zeros({3}), zeros({2, 3})),
                      Contains("infonce_cross_entropy") && Contains("[3] and [2, 3]"));
  REQUIRE_THROWS_WITH(l1_loss(zeros({2}), zeros({3})), Contains("l1_loss") && Contains("[2]") && Contains("[3]"));
  REQUIRE_THROWS_WITH(bce_with_logits(zeros({2, 1}), zeros({2})), Contains("bce_with_logits"));
}
