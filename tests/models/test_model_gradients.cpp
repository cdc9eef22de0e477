#include <catch2/catch.hpp>

#include "../core/grad_helpers.h"
#include "core/ops.h"
#include "core/random.h"
#include "model_fixtures.h"
#include "models/key_model.h"
#include "models/respc.h"

using namespace rag6d;
using test::leaf;

TEST_CASE("gradcheck: ReSPC self-attention, PointNet and cross-attention") {
  RespcConfig c;
  c.self_attention_dim = 4;
  c.self_attention_heads = 2;
  c.pointnet_hidden = {6};
  c.cross_attention_heads = 2;
  Respc respc(c, /*kb_width=*/7, /*image_width=*/8, /*global_width=*/3);
  respc.to(DType::F64);
  CHECK_GRADS([&](const std::vector<Tensor>& in) { return respc.self_attend(in[0]); }, {leaf({1, 5, 7}, 1)});
  CHECK_GRADS([&](const std::vector<Tensor>& in) { return respc.attend(in[2], respc.point_features(in[0], in[1])); },
              {leaf({2, 5, 4}, 2), leaf({2, 3}, 3), leaf({2, 8, 2, 3}, 4)});
}

TEST_CASE("ReSPC with respc.self_attention_skip: F_sa = SelfAttention(F_b) + W F_b, other weights unchanged") {
  RespcConfig c{4, 2, {6}, 2};
  default_generator().seed(7);
  Respc plain(c, /*kb_width=*/7, /*image_width=*/8, /*global_width=*/3);
  c.self_attention_skip = true;
  default_generator().seed(7);
  Respc skip(c, 7, 8, 3);
  for (Respc* r : {&plain, &skip}) r->to(DType::F64);
  const auto with_skip = skip.named_parameters(), without = plain.named_parameters();
  REQUIRE(with_skip.size() == without.size() + 2);  // the skip's weight and bias, last
  for (size_t i = 0; i < without.size(); ++i) {
    CHECK(with_skip[i].first == without[i].first);
    CHECK(test::max_diff(with_skip[i].second, without[i].second) == 0);
  }
  REQUIRE(skip.self_attention_skip);
  const Tensor rows = test::constant({1, 5, 7}, 5);
  CHECK(test::max_diff(skip.self_attend(rows), add(plain.self_attend(rows), skip.self_attention_skip->forward(rows))) <
        1e-12);
  CHECK_GRADS([&](const std::vector<Tensor>& in) { return skip.self_attend(in[0]); }, {leaf({1, 5, 7}, 6)});
}

TEST_CASE("gradcheck: key model w.r.t. points and the learnable KB features") {
  KeyModelConfig c;
  c.geometry = {6, 2, 4};
  c.visual = {5, 2, 3};
  c.fusion = {6, 2, 4};
  c.omega_0 = 3.0;  // a gentler Siren keeps central differences accurate
  const KnowledgeBase kb = test::random_knowledge_base(2, 6, 5, 9);
  KeyModel keys(c, true, 5, {{2, {kb.points, kb.features}}});
  keys.to(DType::F64);
  // Far from the Voronoi boundaries of the KB points, so the nearest point does not change under eps.
  const Tensor points = add(kb.points.to(DType::F64), mul(test::constant({6, 3}, 5), 1e-3)).detach().requires_grad_();
  Tensor* features = nullptr;
  for (auto& slot : keys.named_slots())
    if (slot.name == "objects.0.visual_features") features = slot.tensor;
  REQUIRE(features);
  CHECK_GRADS(
      [&](const std::vector<Tensor>& in) {
        *features = in[1];
        return keys.forward(2, in[0]);
      },
      {points, leaf({6, 5}, 6)});
  CHECK(keys.nearest_kb_points(2, kb.points) == std::vector<int64_t>{0, 1, 2, 3, 4, 5});
}
