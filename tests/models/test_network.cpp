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

TEST_CASE("with model.object_slices the rag6d heads have one output slice per object and each image decodes its own") {
  test::ModelSections c = tiny_sections("rag6d");
  c.model.object_slices = true;
  c.model.whole_mask = true;
  Rag6dModel model(c.model, c.kb, tiny_knowledge(c), "");
  REQUIRE(model.has_object_slices());
  const int64_t E = c.model.emb_dim;
  CHECK(model.query_decoder->head->weight.size(0) == 2 * E);  // objects 3 and 7
  CHECK(model.mask_decoder->head->weight.size(0) == 2 * 2);   // visible + whole per object
  Generator gen(3);
  const Tensor images = normalize_imagenet(rand({2, 3, c.model.crop, c.model.crop}, gen));
  model.eval();
  NoGradGuard no_grad;
  const NetworkOutput before = model.forward(images, {7, 3});
  CHECK(before.queries.shape() == Shape{2, E, c.model.crop, c.model.crop});
  CHECK(before.whole_mask_logits.shape() == Shape{2, 1, c.model.crop, c.model.crop});
  // Object 3 (index 0) owns the head's first E query channels and first two mask channels.
  model.query_decoder->head->weight.narrow(0, 0, E).fill_(0.0f);
  model.mask_decoder->head->weight.narrow(0, 0, 2).fill_(0.0f);
  const NetworkOutput after = model.forward(images, {7, 3});
  const std::vector<Tensor> q0 = split(before.queries, {1, 1}, 0), q1 = split(after.queries, {1, 1}, 0);
  const std::vector<Tensor> m0 = split(before.mask_logits, {1, 1}, 0), m1 = split(after.mask_logits, {1, 1}, 0);
  CHECK(test::max_diff(q1[0], q0[0]) == 0);  // object 7's image is untouched
  CHECK(test::max_diff(m1[0], m0[0]) == 0);
  CHECK(test::max_diff(q1[1], q0[1]) > 1e-4);
  CHECK(test::max_diff(m1[1], m0[1]) > 1e-4);
  test::ModelSections shared = tiny_sections("rag6d");
  CHECK_FALSE(Rag6dModel(shared.model, shared.kb, tiny_knowledge(shared), "").has_object_slices());
}

TEST_CASE("with kb.features \"network\" the KB features are checkpointed buffers of the F_i width that steer the queries") {
  test::ModelSections c = tiny_sections("rag6d");
  c.kb.features = "network";
  Rag6dModel model(c.model, c.kb, tiny_knowledge(c), "");
  REQUIRE(model.uses_network_knowledge());
  const int64_t C = model.image_feature_width();
  CHECK(C == model.trunk->stage_channels(2) + c.model.vit.embed_dim);
  std::map<std::string, Tensor> state;
  for (const auto& [name, t] : model.state_dict()) state[name] = t;
  REQUIRE(state.count("knowledge.0.features"));  // objects 3 and 7 in id order, as the key model's
  REQUIRE(state.count("knowledge.1.features"));
  CHECK(state["knowledge.1.features"].shape() == Shape{c.kb.points, C});
  CHECK(model.keys->objects->operator[](0).visual_features.shape() == Shape{c.kb.points, C});

  Generator gen(2);
  const Tensor images = normalize_imagenet(rand({2, 3, c.model.crop, c.model.crop}, gen));
  const Tensor features = model.image_features(images);
  CHECK(features.shape() == Shape{2, C, c.model.crop / 8, c.model.crop / 8});
  CHECK_FALSE(features.requires_grad());

  // One image per forward (the PointNet's batch norms would mix the images' KBs in training mode).
  const std::vector<Tensor> image = split(images, {1, 1}, 0);
  auto queries = [&](int b, int id) {
    model.train();
    return model.forward(image[b], {id}).queries;
  };
  const Tensor before7 = queries(0, 7), before3 = queries(1, 3);
  const Tensor kb7 = randn({c.kb.points, C}, gen);
  model.set_knowledge_features(7, kb7, false);
  CHECK(test::max_diff(state["knowledge.1.features"], kb7) == 0);  // object 7 is index 1
  CHECK(test::max_diff(model.keys->objects->operator[](1).visual_features, zeros({c.kb.points, C})) == 0);
  INFO("queries up to " << test::max_diff(before7, zeros(before7.shape())));
  // The image of object 7 retrieves from the new KB. Only a little at initialisation: the cross-attention
  // is near uniform, so F_r is close to the mean of the PointNet's batch-normalised point features.
  CHECK(test::max_diff(queries(0, 7), before7) > 1e-5);
  CHECK(test::max_diff(queries(1, 3), before3) == 0);     // object 3's does not change
  model.set_knowledge_features(3, kb7, true);
  CHECK(test::max_diff(model.keys->objects->operator[](0).visual_features, kb7) == 0);
  CHECK_THROWS_WITH(model.set_knowledge_features(3, zeros({c.kb.points, C + 1}), false),
                    Catch::Contains("KB features of object 3 must be"));

  test::ModelSections vit_kb = tiny_sections("rag6d");
  Rag6dModel paper(vit_kb.model, vit_kb.kb, tiny_knowledge(vit_kb), "");
  CHECK_FALSE(paper.uses_network_knowledge());
  CHECK_THROWS_WITH(paper.set_knowledge_features(3, kb7, false), Catch::Contains("kb.features \"network\""));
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
