#pragma once
// The two decoders on concat(F_r, F_i) at crop/8 (SPEC §1.3, §2): a U-Net query decoder with
// skips to the trunk's layer1 (crop/4) and stem (crop/2) giving per-pixel query embeddings at crop
// resolution, and a mask decoder giving one visible-mask logit per pixel (no skips as in the paper,
// or the query decoder's skips: model.mask_skips).
#include <memory>
#include <vector>

#include "models/model_config.h"
#include "nn/conv.h"
#include "nn/unet.h"

namespace rag6d {

// Which outputs of a decoder's 1x1 head to compute: for image b, the `width` channels from
// slot[b] * width on (the SurfEmb ablation's object of each image); no slots: all channels.
struct HeadSlots {
  std::vector<int64_t> slot;
  int64_t width = 1;
};

class QueryDecoder : public nn::Module {
 public:
  QueryDecoder(int64_t in_channels, int64_t layer1_channels, int64_t stem_channels,
               const std::vector<DoubleConvWidths>& stages, int64_t emb_dim);
  // x (B, in, H/8, W/8), layer1 (B, l1, H/4, W/4), stem (B, s, H/2, W/2) -> (B, emb_dim, H, W),
  // or (B, slots.width, H, W) with slots
  Tensor forward(const Tensor& x, const Tensor& layer1, const Tensor& stem, const HeadSlots& slots = {});

  std::shared_ptr<nn::ModuleList<nn::DoubleConv>> stages;
  std::shared_ptr<nn::Conv2d> head;
};

class MaskDecoder : public nn::Module {
 public:
  // layer1_channels = stem_channels = 0: no skips.
  MaskDecoder(int64_t in_channels, const std::vector<int>& widths, int64_t out_channels = 1,
              int64_t layer1_channels = 0, int64_t stem_channels = 0);
  // (B, in, H/8, W/8) -> (B, out_channels, H, W) logits (B, slots.width, H, W with slots); layer1
  // and stem as QueryDecoder's, used only when built with skips.
  Tensor forward(const Tensor& x, const Tensor& layer1 = {}, const Tensor& stem = {}, const HeadSlots& slots = {});

  std::shared_ptr<nn::ModuleList<nn::DoubleConv>> stages;
  std::shared_ptr<nn::Conv2d> head;

 private:
  bool skips_ = false;
};

}  // namespace rag6d
