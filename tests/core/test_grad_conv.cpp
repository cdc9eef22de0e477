// conv2d, conv1d, conv_transpose2d: gradchecks for every option, values and gradients against a
// naive direct convolution (including shapes large enough for several im2col tiles, with one and
// two threads), and bad-input errors.
#include <catch2/catch.hpp>

#include <tuple>

#include "core/kernels_conv_winograd.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "grad_helpers.h"

using namespace rag6d;
using test::leaf;

namespace {

using Inputs = std::vector<Tensor>;

// A direct convolution y = conv(x, w) with its gradients dx, dw for an upstream gradient gy, in
// plain loops over flat row-major arrays (the definition, written independently of the kernels).
struct NaiveConv {
  std::vector<double> y, dx, dw;
};

NaiveConv naive_conv2d(const Tensor& x, const Tensor& w, const Conv2dOptions& o, const Tensor& gy) {
  const int64_t N = x.size(0), C = x.size(1), H = x.size(2), W = x.size(3);
  const int64_t O = w.size(0), Cg = w.size(1), KH = w.size(2), KW = w.size(3);
  const int64_t OH = gy.size(2), OW = gy.size(3), Og = O / o.groups;
  const std::vector<double> xv = x.to_doubles(), wv = w.to_doubles(), gv = gy.to_doubles();
  NaiveConv r{std::vector<double>(gv.size()), std::vector<double>(xv.size()), std::vector<double>(wv.size())};
  for (int64_t n = 0; n < N; ++n)
    for (int64_t oc = 0; oc < O; ++oc)
      for (int64_t oh = 0; oh < OH; ++oh)
        for (int64_t ow = 0; ow < OW; ++ow) {
          const int64_t yi = ((n * O + oc) * OH + oh) * OW + ow;
          for (int64_t c = 0; c < Cg; ++c)
            for (int64_t kh = 0; kh < KH; ++kh)
              for (int64_t kw = 0; kw < KW; ++kw) {
                const int64_t ih = oh * o.stride_h - o.pad_h + kh * o.dilation_h;
                const int64_t iw = ow * o.stride_w - o.pad_w + kw * o.dilation_w;
                if (ih < 0 || ih >= H || iw < 0 || iw >= W) continue;
                const int64_t xi = ((n * C + (oc / Og) * Cg + c) * H + ih) * W + iw;
                const int64_t wi = ((oc * Cg + c) * KH + kh) * KW + kw;
                r.y[yi] += xv[xi] * wv[wi];
                r.dx[xi] += gv[yi] * wv[wi];
                r.dw[wi] += gv[yi] * xv[xi];
              }
        }
  return r;
}

void check_close(const std::vector<double>& actual, const std::vector<double>& expected, double tol) {
  REQUIRE(actual.size() == expected.size());
  double worst = 0;
  for (size_t i = 0; i < actual.size(); ++i) worst = std::max(worst, std::abs(actual[i] - expected[i]));
  CHECK(worst <= tol);
}

// The kernel geometry of a 3x3 stride-1 conv2d of x (N, C, H, W) by w (O, C, 3, 3).
ConvGeometry geometry_of(const Shape& x, const Shape& w, int pad) {
  ConvGeometry g;
  g.batch = x[0], g.channels = x[1], g.height = x[2], g.width = x[3];
  g.out_channels = w[0], g.kernel_h = w[2], g.kernel_w = w[3], g.pad_h = g.pad_w = pad;
  g.out_height = conv_out_size(x[2], w[2], 1, pad, 1);
  g.out_width = conv_out_size(x[3], w[3], 1, pad, 1);
  return g;
}

// conv2d forward and backward (float32) against the naive loops.
void check_conv2d_values(const Shape& xs, const Shape& ws, const Conv2dOptions& o) {
  Generator gen(42);
  Tensor x = randn(xs, gen).requires_grad_(), w = randn(ws, gen).requires_grad_(),
         b = randn({ws[0]}, gen).requires_grad_();
  Tensor y = conv2d(x, w, b, o);
  Tensor gy = randn(y.shape(), gen);
  y.backward(gy);
  NaiveConv ref = naive_conv2d(x, w, o, gy);
  // The bias adds to every output pixel of its channel; its gradient sums those of gy.
  const int64_t channels = y.size(1), pixels = y.size(2) * y.size(3);
  const std::vector<double> bv = b.to_doubles(), gv = gy.to_doubles();
  std::vector<double> db(channels, 0.0);
  for (size_t i = 0; i < ref.y.size(); ++i) {
    const int64_t c = int64_t(i) / pixels % channels;
    ref.y[i] += bv[c];
    db[c] += gv[i];
  }
  const double tol = 1e-4 * std::sqrt(double(w.numel() / ws[0]));
  const double sum_tol = tol * std::sqrt(double(xs[0] * pixels));  // sums over the batch and the pixels
  check_close(y.to_doubles(), ref.y, tol);
  check_close(x.grad().to_doubles(), ref.dx, tol);
  check_close(w.grad().to_doubles(), ref.dw, sum_tol);
  check_close(b.grad().to_doubles(), db, sum_tol);
}

}  // namespace

TEST_CASE("gradcheck: conv2d with padding, stride, dilation, groups, bias") {
  auto conv = [](Conv2dOptions o) {
    return [o](const Inputs& in) { return conv2d(in[0], in[1], in.size() > 2 ? in[2] : Tensor(), o); };
  };
  CHECK_GRADS(conv(Conv2dOptions::square(1, 1)), {leaf({2, 3, 5, 5}, 1), leaf({4, 3, 3, 3}, 2), leaf({4}, 3)});
  CHECK_GRADS(conv(Conv2dOptions::square(2, 1)), {leaf({1, 2, 6, 5}, 4), leaf({3, 2, 3, 3}, 5)});
  CHECK_GRADS(conv(Conv2dOptions::square(1, 2, 2)), {leaf({1, 2, 5, 5}, 6), leaf({2, 2, 3, 3}, 7)});
  CHECK_GRADS(conv(Conv2dOptions::square(1, 1, 1, 2)), {leaf({2, 4, 4, 4}, 8), leaf({6, 2, 3, 3}, 9), leaf({6}, 10)});
  CHECK_GRADS(conv({2, 1, 0, 1, 1, 2, 1}), {leaf({1, 2, 5, 6}, 11), leaf({2, 2, 2, 3}, 12)});        // asymmetric
  CHECK_GRADS(conv({}), {leaf({2, 3, 3, 4}, 13), leaf({5, 3, 1, 1}, 14), leaf({5}, 15)});            // pointwise GEMM
  CHECK_GRADS(conv(Conv2dOptions::square(2, 0)), {leaf({1, 3, 4, 4}, 16), leaf({2, 3, 1, 1}, 17)});  // strided 1x1
}

TEST_CASE("Winograd F(2x2, 3x3) equals the direct convolution in float64 and float32: odd sizes, padding 0-2, bias") {
  // Called directly, on shapes too small for conv2d to choose Winograd, so that float64 shows
  // any error beyond rounding.
  for (const auto& [xs, ws, pad] :
       std::vector<std::tuple<Shape, Shape, int>>{{{1, 3, 10, 16}, {4, 3, 3, 3}, 1},
                                                  {{2, 5, 11, 17}, {3, 5, 3, 3}, 0},  // odd output sizes
                                                  {{1, 2, 7, 15}, {2, 2, 3, 3}, 2},
                                                  {{1, 4, 200, 33}, {5, 4, 3, 3}, 1},  // several bands of tile rows
                                                  // two GEMM M blocks and K blocks of the packed weights
                                                  {{1, 300, 6, 16}, {500, 300, 3, 3}, 1}}) {
    INFO("x " << shape_str(xs) << " w " << shape_str(ws) << " pad " << pad);
    const ConvGeometry g = geometry_of(xs, ws, pad);
    REQUIRE(winograd_fits(g));
    Generator gen(9);
    const Tensor x = randn(xs, gen, DType::F64), w = randn(ws, gen, DType::F64), bias = randn({ws[0]}, gen, DType::F64);
    const Tensor gy = randn({xs[0], ws[0], g.out_height, g.out_width}, gen, DType::F64);
    const NaiveConv ref = naive_conv2d(x, w, Conv2dOptions::square(1, pad), gy);
    Tensor y = Tensor::empty(gy.shape(), DType::F64), dw = Tensor::empty(w.shape(), DType::F64);
    winograd_forward<double>(g, x.data<double>(), w.data<double>(), bias.data<double>(), y.data<double>());
    winograd_backward_weight<double>(g, x.data<double>(), gy.data<double>(), dw.data<double>());
    std::vector<double> expected = ref.y;
    const std::vector<double> b = bias.to_doubles();
    for (size_t i = 0; i < expected.size(); ++i) expected[i] += b[i / g.out_size() % ws[0]];
    check_close(y.to_doubles(), expected, 1e-12);
    check_close(dw.to_doubles(), ref.dw, 1e-10);
    // float32: the products on sgemm with each point's weights packed once per call.
    const Tensor xf = x.to(DType::F32), wf = w.to(DType::F32), bf = bias.to(DType::F32);
    Tensor yf = Tensor::empty(gy.shape(), DType::F32);
    winograd_forward<float>(g, xf.data<float>(), wf.data<float>(), bf.data<float>(), yf.data<float>());
    double scale = 1;
    for (double v : expected) scale = std::max(scale, std::abs(v));
    check_close(yf.to_doubles(), expected, 1e-5 * scale);
  }
  CHECK_FALSE(winograd_fits(geometry_of({1, 4, 12, 12}, {4, 4, 3, 3}, 1)));  // rows shorter than a vector
  // conv2d runs it for many channels and tiles only (core/kernels_conv_winograd.cpp has the measurements).
  CHECK(winograd_applies(geometry_of({16, 64, 28, 28}, {64, 64, 3, 3}, 1)));
  CHECK_FALSE(winograd_applies(geometry_of({1, 512, 7, 7}, {512, 512, 3, 3}, 1)));
  CHECK_FALSE(winograd_applies(geometry_of({16, 32, 64, 64}, {32, 32, 3, 3}, 1)));
}

TEST_CASE("gradcheck: conv2d on non-contiguous input and weight") {
  auto conv = [](const Inputs& in) {
    return conv2d(in[0].permute({0, 3, 1, 2}), in[1].transpose(0, 1), Tensor(), Conv2dOptions::square(1, 1));
  };
  CHECK_GRADS(conv, {leaf({2, 4, 5, 3}, 1), leaf({3, 2, 3, 3}, 2)});  // NHWC input, (in, out) weight
  auto pointwise = [](const Inputs& in) { return conv2d(in[0].slice(3, 0, 6, 2), in[1]); };
  CHECK_GRADS(pointwise, {leaf({1, 2, 3, 6}, 3), leaf({3, 2, 1, 1}, 4)});
}

TEST_CASE("gradcheck: conv1d including k = 1, stride, padding, dilation, groups") {
  auto conv = [](int stride, int pad, int dilation, int groups) {
    return [=](const Inputs& in) {
      return conv1d(in[0], in[1], in.size() > 2 ? in[2] : Tensor(), stride, pad, dilation, groups);
    };
  };
  CHECK_GRADS(conv(1, 0, 1, 1), {leaf({2, 3, 5}, 1), leaf({4, 3, 1}, 2), leaf({4}, 3)});
  CHECK_GRADS(conv(2, 1, 2, 2), {leaf({2, 4, 7}, 4), leaf({2, 2, 3}, 5), leaf({2}, 6)});
  CHECK_GRADS(conv(1, 1, 1, 1), {leaf({1, 3, 6}, 7), leaf({2, 3, 3}, 8)});
  auto permuted = [](const Inputs& in) { return conv1d(in[0].transpose(1, 2), in[1]); };  // (N, L, C) features
  CHECK_GRADS(permuted, {leaf({2, 5, 3}, 9), leaf({4, 3, 1}, 10)});
}

TEST_CASE("gradcheck: conv_transpose2d with stride, padding, output_padding, dilation, groups") {
  auto deconv = [](int stride, int pad, int output_padding, int dilation, int groups) {
    return [=](const Inputs& in) {
      return conv_transpose2d(in[0], in[1], in.size() > 2 ? in[2] : Tensor(), stride, pad, output_padding, dilation,
                              groups);
    };
  };
  CHECK_GRADS(deconv(1, 0, 0, 1, 1), {leaf({1, 2, 3, 3}, 1), leaf({2, 3, 2, 2}, 2), leaf({3}, 3)});
  CHECK_GRADS(deconv(2, 1, 1, 1, 1), {leaf({2, 3, 3, 2}, 4), leaf({3, 2, 3, 3}, 5), leaf({2}, 6)});
  CHECK_GRADS(deconv(2, 0, 1, 2, 2), {leaf({1, 4, 2, 3}, 7), leaf({4, 1, 2, 2}, 8)});
  CHECK_GRADS(deconv(1, 0, 1, 2, 1), {leaf({1, 2, 3, 3}, 11), leaf({2, 2, 2, 2}, 12)});  // output_padding >= stride
  auto permuted = [](const Inputs& in) { return conv_transpose2d(in[0].permute({0, 3, 1, 2}), in[1], Tensor(), 2, 1); };
  CHECK_GRADS(permuted, {leaf({1, 3, 3, 2}, 9), leaf({2, 2, 4, 4}, 10)});
}

TEST_CASE("conv2d values and gradients match a naive direct convolution") {
  test::with_one_and_two_threads([] {
    check_conv2d_values({3, 5, 9, 8}, {4, 5, 3, 3}, Conv2dOptions::square(1, 1));
    check_conv2d_values({2, 6, 11, 10}, {6, 2, 3, 3}, {2, 1, 1, 2, 1, 2, 3});        // stride, dilation, groups
    check_conv2d_values({2, 3, 17, 17}, {8, 3, 7, 7}, Conv2dOptions::square(2, 3));  // a stem-like 7x7
    check_conv2d_values({4, 6, 5, 7}, {3, 6, 1, 1}, {});                             // pointwise
    // The same small images one at a time: one GEMM per image (batches of small images share
    // their GEMMs, below).
    check_conv2d_values({1, 5, 9, 8}, {4, 5, 3, 3}, Conv2dOptions::square(1, 1));
    check_conv2d_values({1, 6, 11, 10}, {6, 2, 3, 3}, {2, 1, 1, 2, 1, 2, 3});
    check_conv2d_values({1, 3, 17, 17}, {8, 3, 7, 7}, Conv2dOptions::square(2, 3));
    check_conv2d_values({1, 6, 5, 7}, {3, 6, 1, 1}, {});
    // Enough work to spread images (and groups) over the threads.
    check_conv2d_values({4, 8, 16, 16}, {8, 8, 3, 3}, Conv2dOptions::square(1, 1));
    check_conv2d_values({4, 16, 16, 16}, {16, 4, 3, 3}, Conv2dOptions::square(1, 1, 1, 4));
    // Several im2col tiles per image (the tile holds about 1 MB of patches).
    check_conv2d_values({1, 8, 64, 64}, {4, 8, 3, 3}, Conv2dOptions::square(1, 1));
    check_conv2d_values({1, 256, 40, 40}, {4, 256, 1, 1}, {});
    // Winograd through conv2d (float32), images spread over the threads; the input gradient runs
    // it on the adjoint geometry.
    REQUIRE(winograd_applies(geometry_of({4, 64, 32, 32}, {64, 64, 3, 3}, 1)));
    check_conv2d_values({4, 64, 32, 32}, {64, 64, 3, 3}, Conv2dOptions::square(1, 1));
  });
}

TEST_CASE("conv2d on batches of small images (128 output pixels or fewer) shares GEMMs between images") {
  test::with_one_and_two_threads([] {
    check_conv2d_values({9, 4, 8, 8}, {6, 4, 3, 3}, Conv2dOptions::square(1, 1));      // 3 blocks of 3 images
    check_conv2d_values({7, 8, 6, 5}, {8, 2, 3, 3}, {1, 2, 1, 0, 1, 1, 4});            // groups, asymmetric
    check_conv2d_values({16, 16, 4, 4}, {32, 16, 3, 3}, Conv2dOptions::square(2, 1));  // 2 x 2 outputs, one block
    check_conv2d_values({6, 3, 6, 6}, {4, 3, 1, 1}, {});                               // pointwise
    check_conv2d_values({5, 2, 7, 7}, {3, 2, 3, 3}, Conv2dOptions::square(1, 2, 2));   // dilation
    // Enough work for the blocks to be spread over the threads: 8 blocks of 4 images.
    check_conv2d_values({32, 32, 8, 8}, {32, 32, 3, 3}, Conv2dOptions::square(1, 1));
  });
}

TEST_CASE("conv2d bias and conv1d agree with their definitions") {
  Generator gen(5);
  Tensor x = randn({2, 3, 6}, gen), w = randn({4, 3, 2}, gen), b = randn({4}, gen);
  Tensor y = conv1d(x, w, b, 2, 1);
  REQUIRE(y.shape() == Shape{2, 4, 4});
  Tensor y2 = conv2d(x.unsqueeze(2), w.unsqueeze(2), b, {1, 2, 0, 1, 1, 1, 1}).squeeze(2);
  check_close(y.to_doubles(), y2.to_doubles(), 0);
  Tensor no_bias = conv1d(x, w, Tensor(), 2, 1);
  CHECK(y.at({1, 2, 3}) == Approx(no_bias.at({1, 2, 3}) + b.at({2})).margin(1e-6));
}

TEST_CASE("conv_transpose2d values: hand-computed cases and the adjoint of conv2d") {
  // Stride 2 with a 2x2 kernel of ones copies every input pixel into a 2x2 block.
  Tensor x = from_vector({1, 2, 3, 4}, {1, 1, 2, 2});
  Tensor y = conv_transpose2d(x, ones({1, 1, 2, 2}), Tensor(), 2);
  CHECK(y.to_floats() == std::vector<float>{1, 1, 2, 2, 1, 1, 2, 2, 3, 3, 4, 4, 3, 3, 4, 4});
  // Stride 1: overlapping kernels add up; padding 1 then crops the border.
  Tensor k = from_vector({1, 10, 100, 1000}, {1, 1, 2, 2});
  Tensor full = conv_transpose2d(x, k, from_vector({0.5f}, {1}), 1);
  CHECK(full.to_floats() == std::vector<float>{1.5, 12.5, 20.5, 103.5, 1234.5, 2040.5, 300.5, 3400.5, 4000.5});
  CHECK(conv_transpose2d(x, k, Tensor(), 1, 1).to_floats() == std::vector<float>{1234});

  // <conv_transpose(u), v> = <u, conv(v)> for the convolution it is the adjoint of.
  auto check_adjoint = [](const Shape& us, const Shape& ws, int stride, int pad, int output_padding, int groups,
                          const Shape& expected) {
    Generator gen(9);
    Tensor u = randn(us, gen), w = randn(ws, gen);
    Tensor t = conv_transpose2d(u, w, Tensor(), stride, pad, output_padding, 1, groups);
    REQUIRE(t.shape() == expected);
    Tensor v = randn(t.shape(), gen);
    Tensor cv = conv2d(v, w, Tensor(), Conv2dOptions::square(stride, pad, 1, groups));
    REQUIRE(cv.shape() == u.shape());
    CHECK(sum(mul(t, v)).item() == Approx(sum(mul(u, cv)).item()).epsilon(1e-4));
  };
  test::with_one_and_two_threads([&] {
    check_adjoint({2, 6, 4, 3}, {6, 2, 3, 3}, 2, 1, 1, 3, {2, 6, 8, 6});
    check_adjoint({4, 16, 12, 12}, {16, 8, 4, 4}, 2, 1, 0, 1, {4, 8, 24, 24});  // a decoder's 2x upsampling
  });
}

TEST_CASE("convolutions reject bad shapes and arguments, naming the op and the shapes") {
  const Tensor x = zeros({2, 4, 5, 5}), w = zeros({6, 2, 3, 3});
  using Catch::Contains;
  CHECK_THROWS_AS(conv2d(zeros({4, 5, 5}), w), std::invalid_argument);
  CHECK_THROWS_WITH(conv2d(zeros({4, 5, 5}), w), Contains("conv2d") && Contains("[4, 5, 5]"));
  CHECK_THROWS_WITH(conv2d(x, w), Contains("conv2d: input [2, 4, 5, 5] has 4 channels") && Contains("[6, 2, 3, 3]"));
  CHECK_THROWS_WITH(conv2d(x, zeros({6, 1, 3, 3}), Tensor(), Conv2dOptions::square(1, 0, 1, 4)),
                    Contains("groups 4 must divide"));
  CHECK_THROWS_WITH(conv2d(x, zeros({6, 4, 7, 7})), Contains("too small") && Contains("[6, 4, 7, 7]"));
  CHECK_THROWS_WITH(conv2d(x, zeros({6, 4, 3, 3}), zeros({5})), Contains("bias [5]"));
  CHECK_THROWS_WITH(conv2d(x, zeros({6, 4, 3, 3}), Tensor(), Conv2dOptions::square(0, 0)), Contains("stride [0, 0]"));
  CHECK_THROWS_WITH(conv2d(x, zeros({6, 4, 3, 3}, DType::F64)), Contains("dtypes differ"));
  CHECK_THROWS_WITH(conv1d(zeros({2, 4, 5}), zeros({3, 2, 3})), Contains("conv1d: input [2, 4, 5] has 4 channels"));
  CHECK_THROWS_WITH(conv1d(x, zeros({3, 4, 3})), Contains("conv1d: expected input (N, C, L)"));
  CHECK_THROWS_WITH(conv_transpose2d(x, zeros({3, 2, 3, 3})), Contains("conv_transpose2d: input [2, 4, 5, 5]"));
  CHECK_THROWS_WITH(conv_transpose2d(x, zeros({4, 2, 3, 3}), Tensor(), 2, 0, 2), Contains("output_padding 2"));
  CHECK_THROWS_WITH(conv_transpose2d(zeros({1, 4, 1, 1}), zeros({4, 2, 1, 1}), Tensor(), 1, 1),
                    Contains("empty output"));
  CHECK_THROWS_WITH(conv_transpose2d(x, zeros({4, 2, 3, 3}), zeros({4})), Contains("bias [4]"));
}
