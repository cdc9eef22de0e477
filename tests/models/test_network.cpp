#include <catch2/catch.hpp>

#include "../core/grad_helpers.h"
#include "core/autograd.h"
#include "core/gradcheck.h"
#include "core/log.h"
#include "model_fixtures.h"
#include "models/rag6d_model.h"
#include "nn/batchnorm_folding.h"
#include "nn/norm.h"

using namespace rag6d;

namespace {
std::map<int, KnowledgeBase> tiny_knowledge(const test::ModelSections& c) {
  std::map<int, KnowledgeBase> kbs;
  for (int id : {3, 7}) kbs[id] = test::random_knowledge_base(id, c.kb.points, c.model.vit.embed_dim, id);
  return kbs;
}

// The tiny.json sections for `variant` ("rag6d" or "surfemb"), for objects 3 and 7.
test::ModelSections tiny_sections(const std::string& variant) {
  test::ModelSections c = test::load_model_sections("tiny.json");
  c.model.variant = variant;
  if (c.model.variant == "surfemb") c.model.keys.geometry.out = c.model.emb_dim;
  rag6d::set_verbosity(rag6d::Verbosity::quiet);
  return c;
}
}  // namespace

TEST_CASE("the tiny network maps crops to queries and mask logits at crop resolution") {
  for (const char* variant : {"rag6d", "surfemb"}) {
    INFO(variant);
    const test::ModelSections c = tiny_sections(variant);
    Rag6dModel model(c.model, c.kb, tiny_knowledge(c), "");
    Generator gen(1);
    const Tensor images = normalize_imagenet(rand({2, 3, c.model.crop, c.model.crop}, gen));
    const NetworkOutput out = model.forward(images, {7, 3});
    CHECK(out.queries.shape() == Shape{2, c.model.emb_dim, c.model.crop, c.model.crop});
    CHECK(out.mask_logits.shape() == Shape{2, 1, c.model.crop, c.model.crop});
    const Tensor k = model.keys->forward(3, rand({5, 3}, gen));
    CHECK(k.shape() == Shape{5, c.model.emb_dim});
    CHECK_THROWS_WITH(model.forward(images, {7, 4}), Catch::Contains("object 4 is not one of the model's objects"));
  }
}

TEST_CASE("with model.whole_mask the mask decoder also gives whole-silhouette logits, one more channel per slice") {
  for (const char* variant : {"rag6d", "surfemb"}) {
    INFO(variant);
    test::ModelSections c = tiny_sections(variant);
    Rag6dModel plain(c.model, c.kb, tiny_knowledge(c), "");
    c.model.whole_mask = true;
    Rag6dModel model(c.model, c.kb, tiny_knowledge(c), "");
    Generator gen(1);
    const Tensor images = normalize_imagenet(rand({2, 3, c.model.crop, c.model.crop}, gen));
    const NetworkOutput out = model.forward(images, {7, 3});
    CHECK(out.mask_logits.shape() == Shape{2, 1, c.model.crop, c.model.crop});
    REQUIRE(out.whole_mask_logits.defined());
    CHECK(out.whole_mask_logits.shape() == Shape{2, 1, c.model.crop, c.model.crop});
    CHECK(test::max_diff(out.mask_logits, out.whole_mask_logits) > 1e-4);  // two outputs, not one twice
    CHECK_FALSE(plain.forward(images, {7, 3}).whole_mask_logits.defined());
    CHECK(model.mask_decoder->head->weight.size(0) == 2 * plain.mask_decoder->head->weight.size(0));
  }
}

TEST_CASE("inference with the batch norms folded gives the eval-mode queries and mask of both variants") {
  for (const char* variant : {"rag6d", "surfemb"}) {
    INFO(variant);
    const test::ModelSections c = tiny_sections(variant);
    Rag6dModel model(c.model, c.kb, tiny_knowledge(c), "");
    Generator gen(2);
    const Tensor images = normalize_imagenet(rand({2, 3, c.model.crop, c.model.crop}, gen));
    model.train();
    for (int i = 0; i < 3; ++i) model.forward(images, {7, 3});  // running statistics away from the identity
    model.eval();
    NoGradGuard no_grad;
    const NetworkOutput before = model.forward(images, {7, 3});
    CHECK(nn::fold_batchnorm(model) > 0);
    for (const auto& [name, module] : model.named_modules())
      if (auto* bn = dynamic_cast<nn::BatchNorm*>(module)) {
        INFO(name);
        CHECK(bn->is_folded());
      }
    const NetworkOutput after = model.forward(images, {7, 3});
    const double query_scale = test::max_diff(before.queries, zeros(before.queries.shape()));
    CHECK(test::max_diff(after.queries, before.queries) < 1e-4 * std::max(1.0, query_scale));
    CHECK(test::max_diff(after.mask_logits, before.mask_logits) < 1e-3);
  }
}
