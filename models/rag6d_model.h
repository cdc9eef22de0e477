#pragma once
// The RAG-6DPose network (SPEC §1-2) and, with model.variant = "surfemb", its no-knowledge-base
// ablation, as one module: the image encoders, ReSPC, the two decoders and the key model.
//
//   trunk (ResNet, trainable):      stem (crop/2), layer1 (crop/4), layer2 (crop/8)
//   ViT (DINOv2, frozen):           patch tokens -> ConvTranspose2d -> crop/8
//   F_i = concat(layer2, ViT up)    global ResNet: F_g (avg-pooled)
//   ReSPC(F_b, F_g, F_i) -> F_r     decoders(concat(F_r, F_i)) -> queries (crop), mask logits (crop)
//
// The SurfEmb variant decodes layer2 alone and has one output slice per object in the decoder
// heads (rag6d too with model.object_slices) and one key Siren per object, as SurfEmb does.
#include <map>
#include <memory>
#include <vector>

#include "models/decoders.h"
#include "models/key_model.h"
#include "models/knowledge_base.h"
#include "models/model_config.h"
#include "models/respc.h"
#include "nn/containers.h"
#include "nn/conv.h"
#include "nn/resnet.h"
#include "nn/vit.h"

namespace rag6d {

// kb.features = "network": one object's KB features (N_p, F_i width), a buffer recomputed by training
// from the network itself (train/network_knowledge_base.h) and saved with the checkpoint.
class ObjectKnowledgeFeatures : public nn::Module {
 public:
  explicit ObjectKnowledgeFeatures(const Tensor& initial);
  Tensor features;
};

struct NetworkOutput {
  Tensor queries;      // (B, emb_dim, crop, crop)
  Tensor mask_logits;        // (B, 1, crop, crop): the visible mask
  Tensor whole_mask_logits;  // (B, 1, crop, crop): the whole silhouette; undefined without model.whole_mask
  // The rag6d variant's ReSPC inputs, for the retrieval loss (models/losses.h); undefined for "surfemb".
  Tensor image_features;  // F_i (B, C, crop/8, crop/8)
  Tensor point_features;  // F_pn (B, N_p, C)
};

class Rag6dModel : public nn::Module {
 public:
  // `knowledge` holds the KB of every object the model handles (only the ids for "surfemb").
  // `base_dir` resolves the encoders' weights paths. `vit`, when given, is the frozen ViT to use
  // (the one the knowledge bases were checked against); otherwise it is built from the config.
  Rag6dModel(const ModelConfig& config, const KbConfig& kb, const std::map<int, KnowledgeBase>& knowledge,
             const std::string& base_dir, std::shared_ptr<nn::VisionTransformer> vit = nullptr);

  // images (B, 3, crop, crop), ImageNet-normalised RGB; obj_ids: the object of each crop.
  NetworkOutput forward(const Tensor& images, const std::vector<int>& obj_ids);

  bool uses_knowledge_base() const { return config.variant == "rag6d"; }
  // One output slice per object in the decoder heads: the SurfEmb variant, or model.object_slices.
  bool has_object_slices() const { return !uses_knowledge_base() || config.object_slices; }
  // kb.features = "network": the KB features come from this network's F_i on the KB views.
  bool uses_network_knowledge() const { return uses_knowledge_base() && kb_config.features == "network"; }
  // F_i = concat(trunk layer2, upsampled ViT) of images (B, 3, crop, crop), without gradient:
  // (B, image_feature_width(), crop/8, crop/8).
  Tensor image_features(const Tensor& images);
  int64_t image_feature_width() const { return image_width_; }
  // Replaces object obj_id's KB features (N_p, image_feature_width()) of kb.features = "network";
  // with `keys_too` also the key model's learnable copy F_b' (a new run's initialisation).
  void set_knowledge_features(int obj_id, const Tensor& features, bool keys_too);
  // The frozen ViT (rag6d variant), e.g. to build knowledge bases with exactly this encoder.
  nn::VisionTransformer* vit_encoder() const { return vit_.get(); }
  const std::vector<int>& object_ids() const { return keys->obj_ids; }

  ModelConfig config;
  KbConfig kb_config;
  std::shared_ptr<nn::ResNet> trunk, global;
  std::shared_ptr<nn::ConvTranspose2d> vit_upsample;
  std::shared_ptr<Respc> respc;
  std::shared_ptr<QueryDecoder> query_decoder;
  std::shared_ptr<MaskDecoder> mask_decoder;
  std::shared_ptr<KeyModel> keys;
  std::shared_ptr<nn::ModuleList<ObjectKnowledgeFeatures>> network_knowledge;  // kb.features = "network"

 private:
  Tensor fuse_vit(const Tensor& layer2, const Tensor& images);  // F_i from the trunk's layer2
  Tensor kb_rows(int obj_id);
  int64_t image_width_ = 0;
  // The ViT is frozen and not part of the state dict: it is rebuilt from its config (and weights).
  std::shared_ptr<nn::VisionTransformer> vit_;
  // F_b per object (N_p, row width), fixed; with kb.features = "network" only [posenc, rgb], the
  // features being `network_knowledge`.
  std::map<int, Tensor> kb_rows_;
};

// ImageNet mean/std normalisation of (B, 3, H, W) RGB in [0, 1].
Tensor normalize_imagenet(const Tensor& rgb01);

}  // namespace rag6d
