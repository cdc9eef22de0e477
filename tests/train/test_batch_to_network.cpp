#include <catch2/catch.hpp>

#include <cmath>

#include "core/log.h"
#include "core/ops.h"
#include "models/losses.h"
#include "models/model_fixtures.h"
#include "models/rag6d_model.h"
#include "train/data_loader.h"
#include "train/test_datasets.h"

using namespace rag6d;

TEST_CASE("a loader batch at tiny.json's crop feeds the network and both losses") {
  test::TinyTrainingSet& set = test::tiny_training_set();
  const test::ModelSections c = test::load_model_sections("tiny.json");
  rag6d::set_verbosity(rag6d::Verbosity::quiet);
  std::map<int, KnowledgeBase> kbs;
  for (const auto& entry : set.models)
    kbs[entry.first] = test::random_knowledge_base(entry.first, c.kb.points, c.model.vit.embed_dim, entry.first);
  Rag6dModel model(c.model, c.kb, kbs, "");
  model.train();

  LoaderOptions o;
  o.batch = 2;
  o.workers = 1;
  o.sample.crop_size = c.model.crop;
  o.sample.n_pos = 32;
  o.sample.n_neg = 32;
  o.sample.augment = true;
  DataLoader loader(set.data, "train", set.models, set.instances, o);
  const TrainingBatch batch = *loader.next();
  const NetworkOutput out = model.forward(batch.images, batch.obj_ids);
  Generator noise(1);
  const std::vector<Generator*> in_sequence(batch.obj_ids.size(), &noise);
  const Tensor l_con = infonce_loss(out.queries, *model.keys, batch.obj_ids, batch.samples, 1e-3, in_sequence);
  const Tensor l_mask = mask_loss(out.mask_logits, batch.masks);
  add(l_con, l_mask).backward();
  INFO("InfoNCE " << l_con.item() << ", mask " << l_mask.item());
  CHECK(std::isfinite(l_con.item()));
  CHECK(l_con.item() > 0);
  CHECK(l_mask.item() > 0);
  CHECK(l_mask.item() < 1);
  double grad_norm = 0;
  for (const Tensor& p : model.parameters())
    if (p.grad().defined()) grad_norm += sum(mul(p.grad(), p.grad())).item();
  CHECK(std::isfinite(grad_norm));
  CHECK(grad_norm > 0);
}
