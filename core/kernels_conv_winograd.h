#pragma once
// Internal: 3x3 stride-1 convolutions by Winograd's minimal filtering F(2x2, 3x3) (Lavin & Gray,
// "Fast Algorithms for Convolutional Neural Networks", 2016). Each 2x2 block of outputs is
// A^T [(G g G^T) . (B^T d B)] A for the 4x4 input tile d around it: per channel pair the 36
// multiplies of a direct 2x2 block become 16 products in the transformed domain, which for all
// channels at once are 16 GEMMs (O x C) x (C x tiles), i.e. 2.25x fewer multiply-adds than im2col.
// The transforms hold only 0, +-1 and +-1/2, so float32 loses no more than a few ulp.
// The input gradient is the same forward run on the adjoint geometry (core/kernels_conv.cpp); the
// weight gradient has its own pass here.
#include "core/kernels_conv.h"

namespace rag6d {

// The shapes the kernels handle: 3x3 kernel, stride 1, dilation 1, one group, rows of at least
// 15 outputs (one vector of 2x2 tiles).
bool winograd_fits(const ConvGeometry& g);
// Those of them where Winograd is faster than the implicit im2col (many channels and tiles):
// what conv2d runs it for.
bool winograd_applies(const ConvGeometry& g);

// out = conv(image, weight) + bias (bias may be null), as conv2d_forward.
template <class T>
void winograd_forward(const ConvGeometry& g, const T* image, const T* weight, const T* bias, T* out);

// grad_weight = the weight gradient (assigned), as conv2d_backward_weight.
template <class T>
void winograd_backward_weight(const ConvGeometry& g, const T* image, const T* grad_out, T* grad_weight);

}  // namespace rag6d
