#include <catch2/catch.hpp>

#include <cmath>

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
