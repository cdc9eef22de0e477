// rag6d model-info: parameters and forward FLOPs per block of a run config's network.
#include <cstdio>
#include <map>

#include "apps/commands.h"
#include "core/autograd.h"
#include "core/flop_counter.h"
#include "core/random.h"
#include "models/rag6d_model.h"
#include "train/run_config.h"

namespace rag6d::cli {

namespace {

int run_model_info(const Args& args) {
  const LoadedConfig loaded = load_run_config(args.get("config"));
  const RunConfig& c = loaded.config;
  // Knowledge bases of the right shape with random content: model-info needs no built KBs.
  Rag6dModel model(c.model, c.kb, {{1, random_knowledge_base(1, c.kb.points, c.model.vit.embed_dim, 1)}},
                   loaded.base_dir);

  FlopProfile profile;
  {
    NoGradGuard no_grad;
    model.eval();
    Generator gen(2);
    const NetworkOutput out = model.forward(rand({1, 3, c.model.crop, c.model.crop}, gen), {1});
    FlopScope scope("keys (n_pos + n_neg points)");
    model.keys->forward(1, rand({c.train.n_pos + c.train.n_neg, 3}, gen));
  }
  std::map<std::string, int64_t> flops(profile.blocks.begin(), profile.blocks.end());

  std::printf("%s: variant %s, crop %d, emb_dim %d\n\n", loaded.path.c_str(), c.model.variant.c_str(), c.model.crop,
              c.model.emb_dim);
  std::printf("%-30s %14s %14s\n", "block", "parameters", "GFLOPs/image");
  int64_t total_params = 0, total_flops = 0;
  auto row = [&](const std::string& name, int64_t params, int64_t f) {
    std::printf("%-30s %14lld %14.3f\n", name.c_str(), static_cast<long long>(params), f / 1e9);
    total_params += params;
    total_flops += f;
  };
  if (nn::VisionTransformer* vit = model.vit_encoder())
    row("vit (frozen)", vit->num_parameters(), flops["vit (frozen)"]);
  for (const auto& [name, child] : model.children()) {
    const std::string key = name == "keys" ? "keys (n_pos + n_neg points)" : name;
    row(name == "keys" ? key : name, child->num_parameters(), flops[key]);
  }
  std::printf("%-30s %14lld %14.3f\n", "total", static_cast<long long>(total_params), total_flops / 1e9);
  std::printf("\ntrainable parameters: %lld (the ViT is frozen; keys include one object's KB features)\n",
              static_cast<long long>(model.num_trainable_parameters()));
  return 0;
}

}  // namespace

const Command cmd_model_info{"model-info",
                             "Print the parameters and forward GFLOPs per block of a run config's network.\n"
                             "FLOPs are those of the matrix products (convolutions, attention, linear layers) for one\n"
                             "crop; the keys row is one image's InfoNCE keys (n_pos + n_neg points).",
                             {{"config", "CFG", "run config (JSON)", "", true}},
                             run_model_info};

}  // namespace rag6d::cli
