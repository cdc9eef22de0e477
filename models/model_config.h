#pragma once
// The "model" and "kb" sections of a run config (SPEC §2-3). Every width is a value here, not a
// constant in code; the defaults are configs/paper.json's network. Keys are declared once with
// NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT, which makes them both the parser (strict:
// unknown keys and wrong types are errors, core/strict_json.h) and the printed defaults.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rag6d {

// {"arch": "dinov2", "embed_dim": 384, "depth": 12, "heads": 6, "patch": 14, "mlp_ratio": 4.0,
//  "registers": 0, "weights": null}
struct VitConfig {
  std::string arch = "dinov2";
  int embed_dim = 768, depth = 12, heads = 12, patch = 14;
  double mlp_ratio = 4.0;
  int registers = 0;
  std::string weights;  // safetensors with the official DINOv2 names; empty = random (with a warning)
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(VitConfig, arch, embed_dim, depth, heads, patch, mlp_ratio, registers,
                                                weights)

// {"arch": "resnet", "depth": 18|34|50|101, "groups": 1, "width_per_group": 64, "weights": null}
struct ResNetConfig {
  std::string arch = "resnet";
  int depth = 34, groups = 1, width_per_group = 64;
  std::string weights;  // safetensors with torchvision's names; empty = random (with a warning)
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ResNetConfig, arch, depth, groups, width_per_group, weights)

// ReSPC (SPEC §2): self-attention over the KB points with q/k/v projecting each row to
// `self_attention_dim`, PointNet on concat(F_sa, F_g), cross-attention from the pixels.
struct RespcConfig {
  int self_attention_dim = 512, self_attention_heads = 8;
  std::vector<int> pointnet_hidden = {1024};  // Conv1d + BatchNorm1d + ReLU widths; the last Conv1d
                                              // is plain and outputs F_i's width
  int cross_attention_heads = 8;
  // A deviation from the paper (docs/design-decisions.md): F_sa = SelfAttention(F_b) + W F_b with a
  // learnt linear W, so each point keeps its own identity while the attention is still near uniform.
  bool self_attention_skip = false;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(RespcConfig, self_attention_dim, self_attention_heads, pointnet_hidden,
                                                cross_attention_heads, self_attention_skip)

// A U-Net stage: double conv (Conv3x3 + ReLU) x 2 with these widths.
struct DoubleConvWidths {
  int mid = 0, out = 0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(DoubleConvWidths, mid, out)

// Siren MLP: `layers` sine layers of width `hidden`, then a linear layer to `out`.
struct SirenWidths {
  int hidden = 256, layers = 3, out = 256;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SirenWidths, hidden, layers, out)

struct KeyModelConfig {
  SirenWidths geometry{256, 3, 128};  // S_g: 3 -> ... -> out
  SirenWidths visual{384, 3, 256};    // S_v: KB visual feature -> ... -> out
  SirenWidths fusion{256, 3, 256};    // S_i: concat(S_g, S_v) -> ... -> emb_dim
  double omega_0 = 30.0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(KeyModelConfig, geometry, visual, fusion, omega_0)

struct ModelConfig {
  // "rag6d" = the full method; "surfemb" = the no-knowledge-base ablation (no ViT, no ReSPC,
  // decoders on the trunk features, keys from S_g alone).
  std::string variant = "rag6d";
  int crop = 224;     // square crop side, a multiple of 8 and of the ViT patch
  int emb_dim = 256;  // query / key embedding width
  VitConfig vit;
  ResNetConfig trunk{"resnet", 101, 32, 8, ""};  // stem, layer1, layer2 (stride 8) are used
  ResNetConfig global{"resnet", 34, 1, 64, ""};  // average-pooled last stage: F_g
  RespcConfig respc;
  // Query U-Net: stage 1 at crop/8, then up + concat layer1, up + concat stem, up (no skip).
  std::vector<DoubleConvWidths> query_decoder = {{1536, 768}, {512, 512}, {512, 512}, {384, 384}};
  // Mask decoder: one double conv per resolution from crop/8 to crop (no skips).
  std::vector<int> mask_decoder = {512, 256, 128, 64};
  // true: the mask decoder also joins layer1 and the stem like the query decoder. Without skips its
  // masks are crop/8 blobs upsampled, which at small crops (64: 8 x 8) lose the outline.
  bool mask_skips = false;
  // true: the mask decoder also predicts the whole (amodal) silhouette, occluded parts included,
  // which the pose score's silhouette term compares renders with (the visible mask still picks the
  // pixels correspondences are drawn from). The visible mask against a whole render counts every
  // occluded pixel as disagreement and pushes occluded objects away (docs/results.md, session 13).
  bool whole_mask = false;
  // true: the rag6d variant's decoders also have one output slice per object, as the SurfEmb
  // ablation's always do (a deviation from the paper, docs/design-decisions.md): with shared heads
  // only ReSPC's retrieval tells one object's queries from another's.
  bool object_slices = false;
  KeyModelConfig keys;
  // The crop's RGB as network input (train/input_normalization.h): "per_crop" standardises each channel
  // by the crop's own mean and std, "imagenet" by ImageNet's. Training and inference use the same.
  std::string input_normalization = "per_crop";
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ModelConfig, variant, crop, emb_dim, vit, trunk, global, respc,
                                                query_decoder, mask_decoder, mask_skips, whole_mask, object_slices,
                                                keys, input_normalization)

struct KbConfig {
  int points = 3000;           // N_p surface points per object (farthest-point subsampled)
  int posenc_frequencies = 4;  // NeRF encoding: xyz, sin/cos(2^k pi xyz), k < frequencies
  int view_level = 1;          // icosphere level of the rendered views: 0, 1, 2 = 12, 42, 162
  int render_size = 224;       // square view renders (a multiple of the ViT patch)
  std::string out = "kb";      // folder of the per-object safetensors, relative to the config
  // Where the points' visual features come from: "vit", the frozen ViT on the views (the paper), or
  // "network", the network's own image features F_i on the views, recomputed every refresh_every
  // training steps and kept in the checkpoint (docs/design-decisions.md).
  std::string features = "vit";
  int refresh_every = 100;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(KbConfig, points, posenc_frequencies, view_level, render_size, out,
                                                features, refresh_every)

// Width of a KB row: positional encoding + rgb + visual feature.
inline int kb_posenc_width(const KbConfig& kb) { return 3 + 6 * kb.posenc_frequencies; }
inline int kb_row_width(const KbConfig& kb, int64_t feature_width) {
  return kb_posenc_width(kb) + 3 + static_cast<int>(feature_width);
}

// Checks the relations between values (crop divisible by 8 and the patch, decoder stage counts,
// key width = emb_dim, known variant and depths); throws ConfigError naming `where` and the key.
void validate_model_config(const ModelConfig& model, const KbConfig& kb, const std::string& where);

}  // namespace rag6d
