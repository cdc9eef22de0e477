#include "models/decoders.h"

#include <stdexcept>
#include <string>

namespace rag6d {

namespace {
std::shared_ptr<nn::Conv2d> conv1x1(int64_t in, int64_t out) {
  nn::ConvOptions o;
  o.in_channels = in;
  o.out_channels = out;
  return std::make_shared<nn::Conv2d>(o);
}

// Four double convs from crop/8 up to crop; the second and third join layer1 and the stem when the
// decoder has skips. `skips` gives each stage's extra input channels.
std::shared_ptr<nn::ModuleList<nn::DoubleConv>> up_stages(int64_t in, const std::vector<DoubleConvWidths>& widths,
                                                          const int64_t (&skips)[4]) {
  auto stages = std::make_shared<nn::ModuleList<nn::DoubleConv>>();
  int64_t channels = in;
  for (size_t i = 0; i < widths.size(); ++i) {
    stages->push_back(std::make_shared<nn::DoubleConv>(channels + skips[i], widths[i].mid, widths[i].out));
    channels = widths[i].out;
  }
  return stages;
}

Tensor decode(nn::ModuleList<nn::DoubleConv>& stages, const Tensor& x, const Tensor& layer1, const Tensor& stem,
              bool skips) {
  Tensor y = stages[0].forward(x);
  y = stages[1].forward(skips ? nn::upsample2x_concat(y, layer1) : nn::upsample2x(y));
  y = stages[2].forward(skips ? nn::upsample2x_concat(y, stem) : nn::upsample2x(y));
  return stages[3].forward(nn::upsample2x(y));
}

// The 1x1 head on x: all its outputs, or (slots given) for each image b only the `width` outputs
// from slots[b] * width on, with the head's weight rows gathered per image and applied as one
// batched product (the SurfEmb ablation computes only each image's own object).
Tensor apply_head(nn::Conv2d& head, const Tensor& x, const HeadSlots& slots) {
  if (slots.slot.empty()) return head.forward(x);
  const int64_t B = x.size(0), C = x.size(1), H = x.size(2), W = x.size(3), w = slots.width;
  const int64_t K = head.options.out_channels / w;
  if (static_cast<int64_t>(slots.slot.size()) != B || K * w != head.options.out_channels)
    throw std::invalid_argument("decoder head: " + std::to_string(slots.slot.size()) + " slots of " +
                                std::to_string(w) + " outputs for a batch of " + std::to_string(B) + " and " +
                                std::to_string(head.options.out_channels) + " outputs");
  const Tensor weight = index_select(head.weight.reshape({K, w * C}), 0, slots.slot).reshape({B, w, C});
  Tensor y = bmm(weight, x.reshape({B, C, H * W}));  // (B, w, H W)
  if (head.bias.defined()) y = add(y, index_select(head.bias.reshape({K, w}), 0, slots.slot).reshape({B, w, 1}));
  return y.reshape({B, w, H, W});
}

}  // namespace

QueryDecoder::QueryDecoder(int64_t in, int64_t layer1_channels, int64_t stem_channels,
                           const std::vector<DoubleConvWidths>& widths, int64_t emb_dim) {
  stages = register_module("stages", up_stages(in, widths, {0, layer1_channels, stem_channels, 0}));
  head = register_module("head", conv1x1(widths.back().out, emb_dim));
}

Tensor QueryDecoder::forward(const Tensor& x, const Tensor& layer1, const Tensor& stem, const HeadSlots& slots) {
  return apply_head(*head, decode(*stages, x, layer1, stem, true), slots);
}

MaskDecoder::MaskDecoder(int64_t in, const std::vector<int>& widths, int64_t out_channels, int64_t layer1_channels,
                         int64_t stem_channels)
    : skips_(layer1_channels > 0) {
  std::vector<DoubleConvWidths> square;
  for (int w : widths) square.push_back({w, w});
  stages = register_module("stages", up_stages(in, square, {0, layer1_channels, stem_channels, 0}));
  head = register_module("head", conv1x1(widths.back(), out_channels));
}

Tensor MaskDecoder::forward(const Tensor& x, const Tensor& layer1, const Tensor& stem, const HeadSlots& slots) {
  return apply_head(*head, decode(*stages, x, layer1, stem, skips_), slots);
}

}  // namespace rag6d
