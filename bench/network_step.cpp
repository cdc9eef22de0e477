#include "bench/network_step.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <map>
#include <vector>

#include "core/autograd.h"
#include "core/log.h"
#include "core/ops.h"
#include "core/random.h"
#include "models/losses.h"
#include "models/rag6d_model.h"
#include "nn/batchnorm_folding.h"
#include "nn/optim.h"
#include "pose/estimate_pose.h"
#include "tests/pose/synthetic_scene.h"
#include "train/inference.h"
#include "train/run_config.h"

namespace rag6d::bench {

namespace {

// Random crops, empty masks and contrastive samples of the config's sizes.
struct RandomBatch {
  Tensor images, masks;
  std::vector<ContrastiveSamples> samples;
  std::vector<int> ids;
};

RandomBatch random_batch(const RunConfig& c, int batch, Generator& gen) {
  const int S = c.model.crop;
  RandomBatch b{
      normalize_imagenet(rand({batch, 3, S, S}, gen)), zeros({batch, 1, S, S}), {}, std::vector<int>(batch, 1)};
  b.samples.resize(batch);
  for (ContrastiveSamples& s : b.samples) {
    for (int i = 0; i < c.train.n_pos; ++i) s.pixels.push_back(gen.randint(0, S * S));
    s.positive_coords = rand({c.train.n_pos, 3}, gen);
    s.negative_coords = rand({c.train.n_neg, 3}, gen);
  }
  return b;
}

test::SyntheticScene pose_scene(const RunConfig& c) {
  test::SceneOptions options;
  options.outlier_fraction = 0.5;
  const double S = c.model.crop;
  // The test scene's camera (f = 180 px for a 64 px crop) scaled to the crop: the box fills it alike.
  options.camera = {180 * S / 64, 180 * S / 64, S / 2 - 0.5, S / 2, int(S), int(S)};
  options.key_count = c.infer.surface_points;
  options.embedding_dim = c.model.emb_dim;
  return test::make_scene(options);
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void time_train_step(const RunConfig& c, Rag6dModel& model, StepResult& r, Generator& gen, int repeat) {
  model.train();
  const RandomBatch b = random_batch(c, r.batch, gen);
  std::vector<Tensor> trainable;
  for (const Tensor& p : model.parameters())
    if (p.requires_grad()) trainable.push_back(p);
  nn::Adam adam({{trainable, c.train.lr}});
  r.train_step = time_runs(1, repeat, [&] {
    adam.zero_grad();
    const NetworkOutput out = model.forward(b.images, b.ids);
    Generator noise(1);
    const std::vector<Generator*> in_sequence(b.ids.size(), &noise);
    const Tensor infonce = infonce_loss(out.queries, *model.keys, b.ids, b.samples, c.train.key_noise, in_sequence);
    add(infonce, mul(mask_loss(out.mask_logits, b.masks), c.train.mask_weight)).backward();
    adam.step();
  });
}

}  // namespace

StepResult run_network_step(const std::string& config_path, int batch, int repeat, bool forward_only) {
  set_verbosity(Verbosity::quiet);
  const LoadedConfig loaded = load_run_config(config_path);
  const RunConfig& c = loaded.config;
  StepResult r;
  r.batch = batch > 0 ? batch : c.train.batch;
  std::map<int, KnowledgeBase> kbs = {{1, random_knowledge_base(1, c.kb.points, c.model.vit.embed_dim, 1)}};
  Rag6dModel model(c.model, c.kb, kbs, loaded.base_dir);
  Generator gen(3);

  if (!forward_only) time_train_step(c, model, r, gen, repeat);
  // Inference: eval mode, then with the batch norms folded into their convolutions as
  // train/inference.cpp runs it (after the training step, as a folded model cannot train).
  model.eval();
  const Tensor one = normalize_imagenet(rand({1, 3, c.model.crop, c.model.crop}, gen));
  auto forward_one = [&] {
    NoGradGuard no_grad;
    model.forward(one, {1});
  };
  r.forward_one_crop_unfolded = time_runs(1, repeat, forward_one);
  nn::fold_batchnorm(model);
  r.forward_one_crop = time_runs(1, repeat, forward_one);
  if (!forward_only) {
    const test::SyntheticScene scene = pose_scene(c);
    const PoseEstimationConfig settings = pose_config(c.infer);
    const auto estimate = [&] { return estimate_pose(scene.query, scene.object, scene.camera, settings); };
    r.pose = time_runs(1, repeat, [&] { estimate(); });
    std::vector<ObjectTimings> objects(std::max(repeat, 1));
    for (ObjectTimings& t : objects) {
      const auto start = std::chrono::steady_clock::now();
      forward_one();
      t.forward_ms = ms_since(start);
      t.pose = estimate().timings;
      t.total_ms = ms_since(start);
    }
    r.stages = summarize_timings(objects, false);
  }
  return r;
}

}  // namespace rag6d::bench
