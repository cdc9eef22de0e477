// Writes what the PyTorch twin (tools/rag6d_twin) needs to recompute a few rag6d training steps
// from the same starting point, and rag6d's results to compare with:
//   OUT/kb/obj_*.safetensors   random knowledge bases (objects 1 and 2), rag6d's KB format
//   OUT/vit.safetensors        the frozen ViT's weights (DINOv2 names; not in the state dict)
//   OUT/initial.safetensors    checkpoint before the first step (config in the metadata)
//   OUT/final.safetensors      checkpoint after the last step, with the Adam state
//   OUT/step.safetensors       the batch (input.*), the first step's outputs (output.*), every
//                              trainable parameter's gradient (grad.<name>) and each step's losses
// The batch is random (crops, visible and whole masks, objects alternating 1 and 2, positive pixels
// and coordinates); the losses are the trainer's (compute_losses); the key noise is 0, as the twin
// cannot draw rag6d's random numbers. Usage:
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
#include "models/rag6d_model.h"
#include "nn/optim.h"
#include "train/checkpoint.h"
#include "train/run_config.h"
#include "train/training_batch.h"
#include "train/training_run.h"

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

// Visible masks with about half of the pixels set, and whole silhouettes holding them (about 3/4).
void random_masks(TrainingBatch& b, int batch, int crop, DType dtype, Generator& gen) {
  std::vector<float> visible = rand({batch, 1, crop, crop}, gen).to_floats();
  std::vector<float> whole = rand({batch, 1, crop, crop}, gen).to_floats();
  for (size_t i = 0; i < visible.size(); ++i) {
    visible[i] = visible[i] < 0.5f ? 1.0f : 0.0f;
    whole[i] = visible[i] > 0 || whole[i] < 0.5f ? 1.0f : 0.0f;
  }
  b.masks = from_vector(visible, {batch, 1, crop, crop}).to(dtype);
  b.whole_masks = from_vector(whole, {batch, 1, crop, crop}).to(dtype);
}

TrainingBatch random_batch(int batch, int crop, int samples, DType dtype, Generator& gen) {
  TrainingBatch b;
  b.images = normalize_imagenet(rand({batch, 3, crop, crop}, gen)).to(dtype);
  random_masks(b, batch, crop, dtype, gen);
  for (int i = 0; i < batch; ++i) {
    b.obj_ids.push_back(1 + i % 2);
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
  if (model.uses_network_knowledge()) {  // what a KB refresh would give, here random: F_b and F_b' alike
    Generator features(11);
    for (int id : {1, 2})
      model.set_knowledge_features(id, randn({c.kb.points, model.image_feature_width()}, features).to(o.dtype), true);
  }
  if (model.vit_encoder()) model.vit_encoder()->to(o.dtype);
  if (model.vit_encoder()) {
    std::map<std::string, Tensor> vit;
    for (const auto& [name, t] : model.vit_encoder()->state_dict()) vit[name] = t;
    save_safetensors(o.out + "/vit.safetensors", vit);
  }
  CheckpointInfo info{0, nlohmann::json(c).dump(), "", 0};
  save_checkpoint(o.out + "/initial.safetensors", model, nullptr, info);

  Generator gen(7);
  const TrainingBatch b = random_batch(o.batch, c.model.crop, o.samples, o.dtype, gen);
  std::map<std::string, Tensor> dump{{"input.images", b.images}, {"input.masks", b.masks}};
  if (c.model.whole_mask) dump["input.whole_masks"] = b.whole_masks;
  std::vector<int64_t> ids(b.obj_ids.begin(), b.obj_ids.end());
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
  for (int step = 0; step < o.steps; ++step) {
    nn::apply_lr_schedule(adam, step, {c.train.warmup_steps, c.train.steps, c.train.decay_steps});
    adam.zero_grad();
    const Losses l = compute_losses(model, b, c.train);  // the trainer's own losses
    const std::string n = std::to_string(step);
    dump["loss.infonce." + n] = l.infonce.detach();
    dump["loss.mask." + n] = l.mask.detach();
    if (l.whole_mask.defined()) dump["loss.whole_mask." + n] = l.whole_mask.detach();
    if (l.retrieval.defined()) dump["loss.retrieval." + n] = l.retrieval.detach();
    l.total.backward();
    if (step == 0) {
      dump["output.queries"] = l.output.queries.detach();
      dump["output.mask_logits"] = l.output.mask_logits.detach();
      if (l.output.whole_mask_logits.defined()) dump["output.whole_mask_logits"] = l.output.whole_mask_logits.detach();
      NoGradGuard no_grad;
      for (int i = 0; i < o.batch; ++i)
        dump["output.keys." + std::to_string(i)] = model.keys->forward(b.obj_ids[i], b.samples[i].positive_coords);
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
