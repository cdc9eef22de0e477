#pragma once
// Resizing a ViT's square grid of position embeddings to another patch grid exactly as the
// official DINOv2 code does with F.interpolate(mode="bicubic", align_corners=False):
//  - offset > 0 (DINOv2 hub models, offset 0.1): scale_factor = (out + offset) / M is passed to
//    PyTorch, the output size is floor(M * scale_factor) = out, and the sampling positions use
//    1 / scale_factor rather than M / out;
//  - offset = 0 (the "_reg" models): the size is given, positions use M / out;
//  - antialias (the "_reg" models): PyTorch's antialiased kernel (Keys cubic a = -0.5 stretched by
//    the downscale factor, weights normalised, no border clamping) instead of the plain one
//    (a = -0.75, border indices clamped).
// Resizing is linear, so it is done as two small matrix products: differentiable and exact.
#include "core/tensor.h"

namespace rag6d::nn {

// The (out, in) matrix resampling a length-`in` signal to length `out` along one axis.
Tensor bicubic_resize_matrix(int64_t in, int64_t out, double offset, bool antialias, DType dtype = DType::F32);

// grid (M, M, D) -> (out_h, out_w, D).
Tensor resize_pos_embed_grid(const Tensor& grid, int64_t out_h, int64_t out_w, double offset, bool antialias);

}  // namespace rag6d::nn
