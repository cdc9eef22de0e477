#include "models/decoders.h"

namespace rag6d {

namespace {
std::shared_ptr<nn::Conv2d> conv1x1(int64_t in, int64_t out) {
  nn::ConvOptions o;
  o.in_channels = in;
  o.out_channels = out;
  return std::make_shared<nn::Conv2d>(o);
}
}  // namespace

QueryDecoder::QueryDecoder(int64_t in, int64_t layer1_channels, int64_t stem_channels,
                           const std::vector<DoubleConvWidths>& widths, int64_t emb_dim) {
  stages = register_module("stages", std::make_shared<nn::ModuleList<nn::DoubleConv>>());
  const int64_t skips[4] = {0, layer1_channels, stem_channels, 0};  // what joins each stage's input
  int64_t channels = in;
  for (size_t i = 0; i < widths.size(); ++i) {
    stages->push_back(std::make_shared<nn::DoubleConv>(channels + skips[i], widths[i].mid, widths[i].out));
    channels = widths[i].out;
  }
  head = register_module("head", conv1x1(channels, emb_dim));
}

Tensor QueryDecoder::forward(const Tensor& x, const Tensor& layer1, const Tensor& stem) {
  Tensor y = (*stages)[0].forward(x);
  y = (*stages)[1].forward(nn::upsample2x_concat(y, layer1));
  y = (*stages)[2].forward(nn::upsample2x_concat(y, stem));
  y = (*stages)[3].forward(nn::upsample2x(y));
  return head->forward(y);
}

MaskDecoder::MaskDecoder(int64_t in, const std::vector<int>& widths, int64_t out_channels, int64_t layer1_channels,
                         int64_t stem_channels)
    : skips_(layer1_channels > 0) {
  stages = register_module("stages", std::make_shared<nn::ModuleList<nn::DoubleConv>>());
  const int64_t skips[4] = {0, layer1_channels, stem_channels, 0};
  int64_t channels = in;
  for (size_t i = 0; i < widths.size(); ++i) {
    stages->push_back(std::make_shared<nn::DoubleConv>(channels + skips[i], widths[i], widths[i]));
    channels = widths[i];
  }
  head = register_module("head", conv1x1(channels, out_channels));
}

Tensor MaskDecoder::forward(const Tensor& x, const Tensor& layer1, const Tensor& stem) {
  if (!skips_) {
    Tensor y = x;
    for (size_t i = 0; i < stages->size(); ++i) y = (*stages)[i].forward(i == 0 ? y : nn::upsample2x(y));
    return head->forward(y);
  }
  Tensor y = (*stages)[0].forward(x);
  y = (*stages)[1].forward(nn::upsample2x_concat(y, layer1));
  y = (*stages)[2].forward(nn::upsample2x_concat(y, stem));
  y = (*stages)[3].forward(nn::upsample2x(y));
  return head->forward(y);
}

}  // namespace rag6d
