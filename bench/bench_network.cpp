// Times the network of a config: the median forward of one crop (no gradient), and the median
// training step (forward, InfoNCE + mask loss, backward) at --batch crops, with random inputs and
// knowledge bases of the config's shape.
//   bench_network CONFIG [--batch B] [--repeat N] [--forward-only]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>

#include "core/autograd.h"
#include "core/ops.h"
#include "core/random.h"
#include "models/losses.h"
#include "models/rag6d_model.h"
#include "train/run_config.h"

using namespace rag6d;

namespace {
template <class F>
double median_seconds(int repeat, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < repeat; ++i) {
    const auto start = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_network CONFIG [--batch B] [--repeat N] [--forward-only]\n");
    return 2;
  }
  int batch = 0, repeat = 3;
  bool forward_only = false;
  for (int i = 2; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--batch") && i + 1 < argc) batch = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--forward-only")) forward_only = true;
  }
  setenv("RAG6D_QUIET", "1", 1);
  const LoadedConfig loaded = load_run_config(argv[1]);
  const RunConfig& c = loaded.config;
  if (batch <= 0) batch = c.train.batch;
  std::map<int, KnowledgeBase> kbs = {{1, random_knowledge_base(1, c.kb.points, c.model.vit.embed_dim, 1)}};
  Rag6dModel model(c.model, c.kb, kbs, loaded.base_dir);
  Generator gen(3);
  const int S = c.model.crop;

  model.eval();
  const Tensor one = normalize_imagenet(rand({1, 3, S, S}, gen));
  const double forward = median_seconds(repeat, [&] {
    NoGradGuard no_grad;
    model.forward(one, {1});
  });
  std::printf("{\"config\": \"%s\", \"forward_one_crop_ms\": %.1f", argv[1], 1e3 * forward);
  if (!forward_only) {
    model.train();
    const Tensor images = normalize_imagenet(rand({batch, 3, S, S}, gen));
    const Tensor masks = zeros({batch, 1, S, S});
    std::vector<ContrastiveSamples> samples(batch);
    for (auto& s : samples) {
      for (int i = 0; i < c.train.n_pos; ++i) s.pixels.push_back(gen.randint(0, S * S));
      s.positive_coords = rand({c.train.n_pos, 3}, gen);
      s.negative_coords = rand({c.train.n_neg, 3}, gen);
    }
    const std::vector<int> ids(batch, 1);
    const double step = median_seconds(repeat, [&] {
      const NetworkOutput out = model.forward(images, ids);
      Generator noise(1);
      const std::vector<Generator*> in_sequence(ids.size(), &noise);
      add(infonce_loss(out.queries, *model.keys, ids, samples, c.train.key_noise, in_sequence), mask_loss(out.mask_logits, masks))
          .backward();
      for (Tensor& p : model.parameters()) p.zero_grad();
    });
    std::printf(", \"batch\": %d, \"train_step_ms\": %.1f", batch, 1e3 * step);
  }
  std::printf("}\n");
  return 0;
}
