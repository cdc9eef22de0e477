#include "models/decoders.h"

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

}  // namespace

QueryDecoder::QueryDecoder(int64_t in, int64_t layer1_channels, int64_t stem_channels,
                           const std::vector<DoubleConvWidths>& widths, int64_t emb_dim) {
  stages = register_module("stages", up_stages(in, widths, {0, layer1_channels, stem_channels, 0}));
  head = register_module("head", conv1x1(widths.back().out, emb_dim));
}

Tensor QueryDecoder::forward(const Tensor& x, const Tensor& layer1, const Tensor& stem) {
  return head->forward(decode(*stages, x, layer1, stem, true));
}

MaskDecoder::MaskDecoder(int64_t in, const std::vector<int>& widths, int64_t out_channels, int64_t layer1_channels,
                         int64_t stem_channels)
    : skips_(layer1_channels > 0) {
  std::vector<DoubleConvWidths> square;
  for (int w : widths) square.push_back({w, w});
  stages = register_module("stages", up_stages(in, square, {0, layer1_channels, stem_channels, 0}));
  head = register_module("head", conv1x1(widths.back(), out_channels));
}

Tensor MaskDecoder::forward(const Tensor& x, const Tensor& layer1, const Tensor& stem) {
  return head->forward(decode(*stages, x, layer1, stem, skips_));
}

}  // namespace rag6d
