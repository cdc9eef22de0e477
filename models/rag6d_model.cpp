#include "models/rag6d_model.h"

#include <stdexcept>

#include "core/autograd.h"
#include "core/flop_counter.h"
#include "core/ops.h"
#include "core/random.h"
#include "models/dino_upsample.h"
#include "models/encoders.h"

namespace rag6d {

namespace {
constexpr uint64_t kHeadSeed = 0x4ead;

// The key model's points and initial F_b'; zeros of the F_i width for kb.features = "network", until
// training sets them from the first KB refresh.
std::map<int, std::pair<Tensor, Tensor>> key_inputs(const std::map<int, KnowledgeBase>& knowledge,
                                                    int64_t network_width) {
  std::map<int, std::pair<Tensor, Tensor>> out;
  for (const auto& [id, kb] : knowledge)
    out[id] = {kb.points, network_width ? zeros({kb.size(), network_width}) : kb.features};
  return out;
}

// Mask channels per output slice: the visible mask, and with model.whole_mask the whole silhouette.
int64_t mask_channels(const ModelConfig& c) { return c.whole_mask ? 2 : 1; }
}  // namespace

ObjectKnowledgeFeatures::ObjectKnowledgeFeatures(const Tensor& initial) : features(initial.contiguous()) {
  register_buffer("features", &features);
}

Tensor normalize_imagenet(const Tensor& rgb) {
  const Tensor mean = from_vector({0.485f, 0.456f, 0.406f}, {1, 3, 1, 1}).to(rgb.dtype());
  const Tensor inv_std = from_vector({1 / 0.229f, 1 / 0.224f, 1 / 0.225f}, {1, 3, 1, 1}).to(rgb.dtype());
  return mul(sub(rgb, mean), inv_std);
}

Rag6dModel::Rag6dModel(const ModelConfig& c, const KbConfig& kb, const std::map<int, KnowledgeBase>& knowledge,
                       const std::string& base_dir, std::shared_ptr<nn::VisionTransformer> vit)
    : config(c), kb_config(kb), vit_(std::move(vit)) {
  if (knowledge.empty()) throw std::invalid_argument("Rag6dModel: no objects");
  const bool use_kb = c.variant == "rag6d";
  const int64_t n_objects = static_cast<int64_t>(knowledge.size());

  trunk = register_module("trunk", make_resnet(c.trunk, 2, base_dir));
  const int64_t stem_ch = 64, layer1_ch = trunk->stage_channels(1), layer2_ch = trunk->stage_channels(2);
  int64_t image_ch = layer2_ch, decoder_in = layer2_ch;

  if (use_kb) {
    if (!vit_) vit_ = make_vit(c.vit, base_dir);
    const int64_t D = c.vit.embed_dim;
    const DinoUpsampleGeometry g = dino_upsample_geometry(c.crop / c.vit.patch, c.crop / 8, "model");
    default_generator().seed(kHeadSeed);
    nn::ConvOptions up;
    up.in_channels = up.out_channels = D;
    up.kernel = 3;
    up.stride = 2;
    up.padding = g.padding;
    up.output_padding = g.output_padding;
    vit_upsample = register_module("vit_upsample", std::make_shared<nn::ConvTranspose2d>(up));
    global = register_module("global", make_resnet(c.global, 4, base_dir));
    image_ch = layer2_ch + D;
    const bool network_kb = kb.features == "network";
    const int64_t row_width = kb_row_width(kb, network_kb ? image_ch : D);
    respc = register_module("respc", std::make_shared<Respc>(c.respc, row_width, image_ch, global->stage_channels(4)));
    decoder_in = 2 * image_ch;
    const int64_t points = knowledge.begin()->second.size();
    for (const auto& [id, base] : knowledge) {
      if (base.size() != points)
        throw std::invalid_argument("Rag6dModel: every knowledge base needs the same point count (object " +
                                    std::to_string(id) + " has " + std::to_string(base.size()) + ", expected " +
                                    std::to_string(points) + ")");
      if (base.features.size(1) != D)
        throw std::invalid_argument("Rag6dModel: the knowledge base of object " + std::to_string(id) +
                                    " has features of width " + std::to_string(base.features.size(1)) +
                                    ", the ViT gives " + std::to_string(D) + "; rebuild it with `rag6d kb`");
      const Tensor rows = base.rows(kb.posenc_frequencies).detach();
      kb_rows_[id] = network_kb ? rows.narrow(1, 0, kb_posenc_width(kb) + 3).contiguous() : rows;
    }
    if (network_kb) {
      network_knowledge = register_module("knowledge", std::make_shared<nn::ModuleList<ObjectKnowledgeFeatures>>());
      for (size_t i = 0; i < kb_rows_.size(); ++i)  // in obj_id order, as the key model indexes objects
        network_knowledge->push_back(std::make_shared<ObjectKnowledgeFeatures>(zeros({points, image_ch})));
    }
  }
  image_width_ = image_ch;
  const int64_t key_visual_width = network_knowledge ? image_ch : c.vit.embed_dim;
  default_generator().seed(kHeadSeed + 1);
  // The SurfEmb variant (and model.object_slices) has one output slice per object in each head.
  const int64_t slices = has_object_slices() ? n_objects : 1;
  query_decoder = register_module("query_decoder", std::make_shared<QueryDecoder>(decoder_in, layer1_ch, stem_ch,
                                                                                  c.query_decoder, c.emb_dim * slices));
  mask_decoder = register_module(
      "mask_decoder", std::make_shared<MaskDecoder>(decoder_in, c.mask_decoder, slices * mask_channels(c),
                                                    c.mask_skips ? layer1_ch : 0, c.mask_skips ? stem_ch : 0));
  keys = register_module(
      "keys", std::make_shared<KeyModel>(c.keys, use_kb, use_kb ? key_visual_width : 0,
                                         key_inputs(knowledge, network_knowledge ? image_ch : 0)));
}

Tensor Rag6dModel::fuse_vit(const Tensor& layer2, const Tensor& images) {
  const int64_t B = images.size(0);
  Tensor patches;
  {
    FlopScope scope("vit (frozen)");
    NoGradGuard frozen;
    patches = vit_->forward(images).patch_tokens.detach();  // (B, P*P, D)
  }
  FlopScope scope("vit_upsample");
  const int64_t P = config.crop / config.vit.patch, D = config.vit.embed_dim;
  return cat({layer2, vit_upsample->forward(patches.transpose(1, 2).reshape({B, D, P, P}))}, 1);
}

Tensor Rag6dModel::image_features(const Tensor& images) {
  if (!uses_knowledge_base()) throw std::logic_error("Rag6dModel::image_features: the SurfEmb variant has no F_i");
  NoGradGuard no_grad;
  return fuse_vit(trunk->forward(images).layers[1], images);
}

void Rag6dModel::set_knowledge_features(int obj_id, const Tensor& features, bool keys_too) {
  if (!uses_network_knowledge())
    throw std::logic_error("Rag6dModel::set_knowledge_features needs kb.features \"network\"");
  const int index = keys->object_index(obj_id);
  Tensor& slot = (*network_knowledge)[index].features;
  if (features.shape() != slot.shape())
    throw std::invalid_argument("Rag6dModel: KB features of object " + std::to_string(obj_id) + " must be " +
                                shape_str(slot.shape()) + ", got " + shape_str(features.shape()));
  NoGradGuard no_grad;
  slot.copy_(features);
  if (keys_too) (*keys->objects)[index].visual_features.copy_(features);
}

Tensor Rag6dModel::kb_rows(int obj_id) {
  const Tensor& fixed = kb_rows_.at(obj_id);
  if (!uses_network_knowledge()) return fixed;
  return cat({fixed, (*network_knowledge)[keys->object_index(obj_id)].features}, 1);
}

NetworkOutput Rag6dModel::forward(const Tensor& images, const std::vector<int>& obj_ids) {
  const int64_t B = images.size(0);
  if (images.dim() != 4 || images.size(1) != 3 || images.size(2) != config.crop || images.size(3) != config.crop)
    throw std::invalid_argument("Rag6dModel: images must be (B, 3, " + std::to_string(config.crop) + ", " +
                                std::to_string(config.crop) + "), got " + shape_str(images.shape()));
  if (static_cast<int64_t>(obj_ids.size()) != B)
    throw std::invalid_argument("Rag6dModel: " + std::to_string(obj_ids.size()) + " object ids for " +
                                std::to_string(B) + " images");
  for (int id : obj_ids) keys->object_index(id);  // validates the ids

  nn::ResNetFeatures t;
  {
    FlopScope scope("trunk");
    t = trunk->forward(images);
  }
  const Tensor &stem = t.conv1, &layer1 = t.layers[0], &layer2 = t.layers[1];
  Tensor decoder_input = layer2;
  NetworkOutput out;
  if (uses_knowledge_base()) {
    Tensor f_g, f_pn;
    const Tensor f_i = fuse_vit(layer2, images);
    {
      FlopScope scope("global");
      f_g = global->forward(images).pool;
    }
    {
      FlopScope scope("respc");
      // F_sa depends only on the object: once per distinct object of the batch.
      std::map<int, Tensor> f_sa_of;
      for (int id : obj_ids)
        if (!f_sa_of.count(id)) f_sa_of[id] = respc->self_attend(kb_rows(id).unsqueeze(0));
      std::vector<Tensor> per_image;
      for (int id : obj_ids) per_image.push_back(f_sa_of[id]);
      f_pn = respc->point_features(cat(per_image, 0), f_g);
      decoder_input = cat({respc->attend(f_i, f_pn), f_i}, 1);
    }
    out.image_features = f_i;
    out.point_features = f_pn;
  }
  // Heads with K objects' outputs: each image computes only its own object's.
  HeadSlots query_slots, mask_slots;
  if (has_object_slices()) {
    for (int id : obj_ids) query_slots.slot.push_back(keys->object_index(id));
    query_slots.width = config.emb_dim;
    mask_slots.slot = query_slots.slot;
    mask_slots.width = mask_channels(config);
  }
  {
    FlopScope scope("query_decoder");
    out.queries = query_decoder->forward(decoder_input, layer1, stem, query_slots);
  }
  {
    FlopScope scope("mask_decoder");
    out.mask_logits = mask_decoder->forward(decoder_input, layer1, stem, mask_slots);
  }
  if (config.whole_mask) {  // channel 0 visible, 1 whole (per object slice with object slices)
    const std::vector<Tensor> masks = split(out.mask_logits, {1, 1}, 1);
    out.mask_logits = masks[0];
    out.whole_mask_logits = masks[1];
  }
  return out;
}

}  // namespace rag6d
