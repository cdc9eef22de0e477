#include <catch2/catch.hpp>

#include "core/autograd.h"
#include "core/gradcheck.h"
#include "models/rag6d_model.h"
#include "model_fixtures.h"

using namespace rag6d;

namespace {
std::map<int, KnowledgeBase> tiny_knowledge(const test::ModelSections& c) {
  std::map<int, KnowledgeBase> kbs;
  for (int id : {3, 7}) kbs[id] = test::random_knowledge_base(id, c.kb.points, c.model.vit.embed_dim, id);
  return kbs;
}
}  // namespace

TEST_CASE("the tiny network maps crops to queries and mask logits at crop resolution") {
  for (const char* variant : {"rag6d", "surfemb"}) {
    INFO(variant);
    test::ModelSections c = test::load_model_sections("tiny.json");
    c.model.variant = variant;
    if (c.model.variant == "surfemb") c.model.keys.geometry.out = c.model.emb_dim;
    setenv("RAG6D_QUIET", "1", 1);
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
