#include <catch2/catch.hpp>

#include "core/log.h"
#include "core/ops.h"
#include "model_fixtures.h"
#include "models/losses.h"
#include "models/rag6d_model.h"
#include "nn/optim.h"

using namespace rag6d;

TEST_CASE("the tiny model overfits a fixed batch") {
  test::ModelSections c = test::load_model_sections("tiny.json");
  rag6d::set_verbosity(rag6d::Verbosity::quiet);
  std::map<int, KnowledgeBase> kbs;
  for (int id : {3, 7}) kbs[id] = test::random_knowledge_base(id, c.kb.points, c.model.vit.embed_dim, id);
  Rag6dModel model(c.model, c.kb, kbs, "");
  model.train();

  const int crop = c.model.crop, n_pos = 48, n_neg = 48;
  Generator gen(4);
  const Tensor images = normalize_imagenet(rand({2, 3, crop, crop}, gen));
  const std::vector<int> obj_ids = {3, 7};
  std::vector<ContrastiveSamples> samples(2);
  Tensor masks = zeros({2, 1, crop, crop});
  for (int b = 0; b < 2; ++b) {
    std::vector<int64_t> rows;
    for (int i = 0; i < n_pos; ++i) {
      samples[b].pixels.push_back(gen.randint(0, crop * crop));
      rows.push_back(gen.randint(0, c.kb.points));
    }
    samples[b].positive_coords = index_select(kbs[obj_ids[b]].points, 0, rows);
    std::vector<int64_t> neg;
    for (int i = 0; i < n_neg; ++i) neg.push_back(gen.randint(0, c.kb.points));
    samples[b].negative_coords = index_select(kbs[obj_ids[b]].points, 0, neg);
    masks.slice(0, b, b + 1).slice(2, 10 + 8 * b, 40).slice(3, 5, 30).fill_(1);
  }

  // At 2e-3 the loss spikes back up now and then (Siren keys, omega_0 = 30), so whether the last
  // step sits in a spike depended on the GEMM's rounding; 1e-3 converges steadily.
  nn::Adam adam({{model.parameters(), 1e-3}});
  double first_infonce = 0, last_infonce = 0, first_mask = 0, last_mask = 0;
  const int steps = 120;
  for (int step = 0; step < steps; ++step) {
    adam.zero_grad();
    const NetworkOutput out = model.forward(images, obj_ids);
    Generator noise(step);
    const std::vector<Generator*> in_sequence(obj_ids.size(), &noise);
    const Tensor l_con = infonce_loss(out.queries, *model.keys, obj_ids, samples, 1e-3, in_sequence);
    const Tensor l_mask = mask_loss(out.mask_logits, masks);
    add(l_con, l_mask).backward();
    adam.step();
    if (step == 0) {
      first_infonce = l_con.item();
      first_mask = l_mask.item();
    }
    last_infonce = l_con.item();
    last_mask = l_mask.item();
  }
  INFO("InfoNCE " << first_infonce << " -> " << last_infonce << ", mask L1 " << first_mask << " -> " << last_mask);
  CHECK(first_infonce > 3.0);  // about log(1 + n_neg) at the start
  CHECK(last_infonce < 0.3 * first_infonce);
  // The L1 loss on sigmoid(logit) (SPEC §1.5) first drops to the all-background solution (the mean of
  // the mask, 0.159 here), where the sigmoid saturates; it does not go below it in this many steps.
  CHECK(last_mask < 0.5 * first_mask);
}
