// Writes what the PyTorch twin (tools/rag6d_twin) needs to recompute a few rag6d training steps
// from the same starting point, and rag6d's results to compare with:
//   OUT/kb/obj_*.safetensors   random knowledge bases (objects 1 and 2), rag6d's KB format
//   OUT/vit.safetensors        the frozen ViT's weights (DINOv2 names; not in the state dict)
//   OUT/initial.safetensors    checkpoint before the first step (config in the metadata)
//   OUT/final.safetensors      checkpoint after the last step, with the Adam state
//   OUT/step.safetensors       the batch (input.*), the first step's outputs (output.*), every
//                              trainable parameter's gradient (grad.<name>) and each step's losses
// The batch is random (crops, masks, objects alternating 1 and 2, positive pixels and coordinates);
// the key noise is 0, as the twin cannot draw rag6d's random numbers. Usage:
//   write_twin_step CONFIG OUT [--variant rag6d|surfemb] [--batch B] [--samples N] [--steps S]
//                   [--lr LR] [--warmup W] [--decay D] [--dtype f32|f64] [--set JSON]
// --set merges a JSON object into the config (e.g. '{"model": {"mask_skips": true}}').
// The lr schedule runs over the S steps: W warm-up steps, and the last D decay linearly.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/autograd.h"
#include "core/ops.h"
#include "core/random.h"
#include "core/safetensors.h"
#include "models/losses.h"
#include "models/rag6d_model.h"
#include "nn/optim.h"
#include "train/checkpoint.h"
#include "train/run_config.h"

namespace {

using namespace rag6d;

struct Options {
  std::string config, out, variant, set;
  DType dtype = DType::F32;
  int batch = 4, samples = 256, steps = 5, warmup = 3, decay = 2;
  double lr = 1e-3;
};

Options parse(int argc, char** argv) {
  if (argc < 3) throw std::invalid_argument("usage: write_twin_step CONFIG OUT [--variant V] [--batch B] ...");
  Options o;
  o.config = argv[1];
  o.out = argv[2];
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string key = argv[i], value = argv[i + 1];
    if (key == "--variant")
      o.variant = value;
    else if (key == "--batch")
      o.batch = std::stoi(value);
    else if (key == "--samples")
      o.samples = std::stoi(value);
    else if (key == "--steps")
      o.steps = std::stoi(value);
    else if (key == "--lr")
      o.lr = std::stod(value);
    else if (key == "--warmup")
      o.warmup = std::stoi(value);
    else if (key == "--decay")
      o.decay = std::stoi(value);
    else if (key == "--set")
      o.set = value;
    else if (key == "--dtype" && (value == "f32" || value == "f64"))
      o.dtype = value == "f64" ? DType::F64 : DType::F32;
    else
      throw std::invalid_argument("write_twin_step: unknown option or value: " + key + " " + value);
  }
  if ((argc - 3) % 2)
    throw std::invalid_argument("write_twin_step: option " + std::string(argv[argc - 1]) + " needs a value");
  return o;
}

struct Batch {
  Tensor images, masks;
  std::vector<int> ids;
  std::vector<ContrastiveSamples> samples;
};

// Masks with about half of the pixels visible.
Tensor random_mask(int batch, int crop, Generator& gen) {
  std::vector<float> v = rand({batch, 1, crop, crop}, gen).to_floats();
  for (float& x : v) x = x < 0.5f ? 1.0f : 0.0f;
  return from_vector(v, {batch, 1, crop, crop});
}

Batch random_batch(int batch, int crop, int samples, DType dtype, Generator& gen) {
  Batch b{
      normalize_imagenet(rand({batch, 3, crop, crop}, gen)).to(dtype), random_mask(batch, crop, gen).to(dtype), {}, {}};
  for (int i = 0; i < batch; ++i) {
    b.ids.push_back(1 + i % 2);
    ContrastiveSamples s;
    for (int k = 0; k < samples; ++k) s.pixels.push_back(gen.randint(0, int64_t(crop) * crop));
    s.positive_coords = sub(mul(rand({samples, 3}, gen), 2.0), scalar_tensor(1.0)).to(dtype);
    s.negative_coords = sub(mul(rand({samples, 3}, gen), 2.0), scalar_tensor(1.0)).to(dtype);
    b.samples.push_back(s);
  }
  return b;
}

Tensor as_tensor(const std::vector<int64_t>& v) {
  std::vector<float> f(v.begin(), v.end());
  return from_vector(f, {static_cast<int64_t>(f.size())});
}

int run(const Options& o) {
  LoadedConfig loaded = load_run_config(o.config);
  RunConfig& c = loaded.config;
  if (!o.set.empty()) {
    nlohmann::json merged = c;
    merged.merge_patch(nlohmann::json::parse(o.set));
    c = merged.get<RunConfig>();
  }
  if (!o.variant.empty()) c.model.variant = o.variant;
  c.train.lr = o.lr;
  c.train.warmup_steps = o.warmup;
  c.train.steps = o.steps;
  c.train.decay_steps = o.decay;
  c.train.key_noise = 0;
  const std::string kb_dir = o.out + "/kb";
  std::filesystem::create_directories(kb_dir);
  std::map<int, KnowledgeBase> kbs;
  for (int id : {1, 2}) {
    KnowledgeBase& kb = kbs[id] = random_knowledge_base(id, c.kb.points, c.model.vit.embed_dim, 10 + id);
    for (Tensor* t : {&kb.points, &kb.normals, &kb.colors, &kb.features}) *t = t->to(o.dtype);
    save_knowledge_base(knowledge_base_path(kb_dir, id), kbs[id]);
  }
  Rag6dModel model(c.model, c.kb, kbs, loaded.base_dir);
  model.to(o.dtype);
  if (model.vit_encoder()) model.vit_encoder()->to(o.dtype);
  if (model.vit_encoder()) {
    std::map<std::string, Tensor> vit;
    for (const auto& [name, t] : model.vit_encoder()->state_dict()) vit[name] = t;
    save_safetensors(o.out + "/vit.safetensors", vit);
  }
  CheckpointInfo info{0, nlohmann::json(c).dump(), "", 0};
  save_checkpoint(o.out + "/initial.safetensors", model, nullptr, info);

  Generator gen(7);
  const Batch b = random_batch(o.batch, c.model.crop, o.samples, o.dtype, gen);
  std::map<std::string, Tensor> dump{{"input.images", b.images}, {"input.masks", b.masks}};
  std::vector<int64_t> ids(b.ids.begin(), b.ids.end());
  dump["input.obj_ids"] = as_tensor(ids);
  for (int i = 0; i < o.batch; ++i) {
    const std::string n = std::to_string(i);
    dump["input.pixels." + n] = as_tensor(b.samples[i].pixels);
    dump["input.positive_coords." + n] = b.samples[i].positive_coords;
    dump["input.negative_coords." + n] = b.samples[i].negative_coords;
  }

  model.train();
  std::vector<Tensor> trainable;
  std::string trainable_names;
  for (const auto& [name, p] : model.named_parameters())
    if (p.requires_grad()) {
      trainable.push_back(p);
      trainable_names += (trainable_names.empty() ? "" : ",") + name;
    }
  nn::Adam adam({{trainable, c.train.lr}});
  Generator unused(0);
  const std::vector<Generator*> noise(b.ids.size(), &unused);
  for (int step = 0; step < o.steps; ++step) {
    nn::apply_lr_schedule(adam, step, {c.train.warmup_steps, c.train.steps, c.train.decay_steps});
    adam.zero_grad();
    const NetworkOutput out = model.forward(b.images, b.ids);
    const Tensor infonce = infonce_loss(out.queries, *model.keys, b.ids, b.samples, 0, noise);
    const Tensor mask =
        mask_loss(out.mask_logits, b.masks, c.train.mask_loss == "bce" ? MaskLoss::BinaryCrossEntropy : MaskLoss::L1);
    const Tensor total = add(infonce, mul(mask, c.train.mask_weight));
    dump["loss.infonce." + std::to_string(step)] = infonce.detach();
    dump["loss.mask." + std::to_string(step)] = mask.detach();
    total.backward();
    if (step == 0) {
      dump["output.queries"] = out.queries.detach();
      dump["output.mask_logits"] = out.mask_logits.detach();
      NoGradGuard no_grad;
      for (int i = 0; i < o.batch; ++i)
        dump["output.keys." + std::to_string(i)] = model.keys->forward(b.ids[i], b.samples[i].positive_coords);
      for (const auto& [name, p] : model.named_parameters())
        if (p.grad().defined()) dump["grad." + name] = p.grad();
    }
    adam.step();
  }
  info.step = o.steps;
  save_checkpoint(o.out + "/final.safetensors", model, &adam, info);
  save_safetensors(
      o.out + "/step.safetensors", dump,
      {{"trainable", trainable_names}, {"steps", std::to_string(o.steps)}, {"config", nlohmann::json(c).dump()}});
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  setenv("RAG6D_QUIET", "1", 1);
  try {
    return run(parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "write_twin_step: %s\n", e.what());
    return 1;
  }
}
