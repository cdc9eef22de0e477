#include <catch2/catch.hpp>

#include <cmath>

#include "../core/grad_helpers.h"
#include "core/ops.h"
#include "models/losses.h"

using namespace rag6d;

TEST_CASE("the mask loss is L1 on the sigmoid or cross-entropy on the logits") {
  const Tensor logits = from_vector(std::vector<float>{-2.0f, 0.0f, 3.0f, 1.0f}, {1, 1, 2, 2});
  const Tensor mask = from_vector(std::vector<float>{0.0f, 1.0f, 1.0f, 0.0f}, {1, 1, 2, 2});
  auto sigmoid = [](double x) { return 1 / (1 + std::exp(-x)); };
  const double l1 = (sigmoid(-2) + (1 - sigmoid(0)) + (1 - sigmoid(3)) + sigmoid(1)) / 4;
  const double bce =
      -(std::log(1 - sigmoid(-2)) + std::log(sigmoid(0)) + std::log(sigmoid(3)) + std::log(1 - sigmoid(1))) / 4;
  CHECK(mask_loss(logits, mask).item() == Approx(l1).epsilon(1e-6));
  CHECK(mask_loss(logits, mask, MaskLoss::BinaryCrossEntropy).item() == Approx(bce).epsilon(1e-6));
  CHECK_THROWS_WITH(mask_loss(logits, zeros({1, 1, 2, 3})), Catch::Contains("differ"));
}

TEST_CASE("the retrieval loss is the cross-entropy of a pixel's F_i cell over the KB points, at its nearest point") {
  RespcConfig c{4, 2, {6}, 2};
  Respc respc(c, /*kb_width=*/7, /*image_width=*/8, /*global_width=*/3);
  respc.to(DType::F64);
  const Tensor f_i = test::constant({1, 8, 2, 2}, 1), f_pn = test::constant({1, 3, 8}, 2);
  const Tensor points = from_vector({0, 0, 0, 1, 0, 0, 0, 1, 0}, {3, 3});
  KeyModelConfig kc;
  kc.geometry = kc.visual = kc.fusion = {4, 1, 2};
  const KeyModel keys(kc, true, 2, {{5, {points, zeros({3, 2})}}});  // object 5's KB: three points
  ContrastiveSamples s;
  s.pixels = {3 * 4 + 1, 2};  // crop 4 in cells of 2 x 2: (y 3, x 1) is in cell (1, 0), (0, 2) in (0, 1)
  s.positive_coords = from_vector({0.1f, 0.8f, 0, 0.9f, 0, 0}, {2, 3}).to(DType::F64);  // points 2, 1
  const Tensor loss = retrieval_loss(respc, keys, f_i, f_pn, {5}, {s}, 4);
  // By hand: the logits of cells 2 and 1 for both heads, targets 2 and 1.
  const Tensor cells = index_select(f_i.reshape({8, 4}).transpose(0, 1), 0, {2, 1});
  const Tensor logits = respc.retrieval_logits(cells.unsqueeze(0), f_pn).reshape({4, 3});
  CHECK(loss.item() == Approx(cross_entropy(logits, {2, 1, 2, 1}).item()).epsilon(1e-12));
  CHECK_GRADS([&](const std::vector<Tensor>& in) { return retrieval_loss(respc, keys, in[0], in[1], {5}, {s}, 4); },
              {test::leaf({1, 8, 2, 2}, 3), test::leaf({1, 3, 8}, 4)});
  CHECK_THROWS_WITH(retrieval_loss(respc, keys, f_i, f_pn, {5, 5}, {s}, 4), Catch::Contains("2 object ids"));
}
