// Pooling and resampling: gradchecks for every option, values computed by hand (PyTorch's
// conventions: count_include_pad, adaptive windows, align_corners, bicubic A = -0.75), and
// bad-input errors.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "core/ops.h"
#include "grad_helpers.h"

using namespace rag6d;
using test::leaf;

namespace {

using Inputs = std::vector<Tensor>;

void check_values(const Tensor& t, const std::vector<double>& expected, double margin = 1e-6) {
  const std::vector<double> v = t.to_doubles();
  REQUIRE(v.size() == expected.size());
  for (size_t i = 0; i < v.size(); ++i) {
    INFO("element " << i);
    CHECK(v[i] == Approx(expected[i]).margin(margin));
  }
}

// (1, 1, 2, 2) = [[1, 2], [3, 4]]: x[i][j] = 1 + j + 2 i, so any interpolation whose weights sum
// to 1 gives 1 + X(c) + 2 X(r), with X the interpolated source coordinate along each axis.
Tensor ramp2x2() { return from_vector({1, 2, 3, 4}, {1, 1, 2, 2}); }
std::vector<double> ramp_values(const std::vector<double>& X) {
  std::vector<double> out;
  for (double r : X)
    for (double c : X) out.push_back(1 + c + 2 * r);
  return out;
}

// grid (1, OH, OW, 2) whose entry (i, j) is (coord(j, OW), coord(i, OH)).
Tensor regular_grid(int64_t out_h, int64_t out_w, const std::function<double(int64_t, int64_t)>& coord) {
  std::vector<double> g;
  for (int64_t i = 0; i < out_h; ++i)
    for (int64_t j = 0; j < out_w; ++j) g.insert(g.end(), {coord(j, out_w), coord(i, out_h)});
  return from_vector(g, {1, out_h, out_w, 2}, DType::F32);
}

}  // namespace

TEST_CASE("gradcheck: max_pool2d, avg_pool2d, adaptive_avg_pool2d") {
  CHECK_GRADS([](const Inputs& in) { return max_pool2d(in[0], 2, 2); }, {leaf({2, 2, 4, 5}, 1)});
  CHECK_GRADS([](const Inputs& in) { return max_pool2d(in[0], 3, 2, 1); }, {leaf({1, 2, 5, 5}, 2)});
  CHECK_GRADS([](const Inputs& in) { return max_pool2d(in[0].permute({0, 3, 1, 2}), 2, 1); }, {leaf({1, 4, 4, 2}, 3)});
  CHECK_GRADS([](const Inputs& in) { return avg_pool2d(in[0], 2, 2); }, {leaf({2, 2, 4, 5}, 4)});
  CHECK_GRADS([](const Inputs& in) { return avg_pool2d(in[0], 3, 2, 1); }, {leaf({1, 2, 5, 6}, 5)});
  CHECK_GRADS([](const Inputs& in) { return avg_pool2d(in[0].transpose(2, 3), 3, 1, 1); }, {leaf({1, 1, 4, 3}, 6)});
  CHECK_GRADS([](const Inputs& in) { return adaptive_avg_pool2d(in[0], 3, 2); }, {leaf({2, 2, 5, 7}, 7)});
  CHECK_GRADS([](const Inputs& in) { return adaptive_avg_pool2d(in[0], 4, 3); },
              {leaf({1, 2, 3, 2}, 8)});  // upsampling
}

TEST_CASE("pooling values: windows, padding, count_include_pad, adaptive windows, NaN") {
  // 4x4 ramp 0..15: 2x2 windows, stride 2.
  Tensor x = arange(16).reshape({1, 1, 4, 4});
  check_values(max_pool2d(x, 2, 2), {5, 7, 13, 15});
  check_values(avg_pool2d(x, 2, 2), {2.5, 4.5, 10.5, 12.5});
  // Padding counts in the average (count_include_pad = true) but never wins a maximum.
  Tensor one = ones({1, 1, 3, 3});
  check_values(avg_pool2d(one, 3, 1, 1), {4 / 9., 6 / 9., 4 / 9., 6 / 9., 1, 6 / 9., 4 / 9., 6 / 9., 4 / 9.});
  check_values(max_pool2d(neg(one), 3, 2, 1), {-1, -1, -1, -1});
  // Adaptive windows [floor(i L / n), ceil((i + 1) L / n)): for L = 5, n = 3: [0,2) [1,4) [3,5).
  check_values(adaptive_avg_pool2d(arange(5).reshape({1, 1, 1, 5}), 1, 3), {0.5, 2, 3.5});
  check_values(adaptive_avg_pool2d(x, 1, 1), {7.5});
  // The gradient of a maximum goes to the argmax only.
  Tensor xg = from_vector({1, 9, 3, 4}, {1, 1, 2, 2}).requires_grad_();
  max_pool2d(xg, 2, 2).backward(full({1, 1, 1, 1}, 2.0));
  check_values(xg.grad(), {0, 2, 0, 0});
  // NaN propagates through max pooling, as in PyTorch.
  Tensor with_nan = from_vector({1, std::numeric_limits<float>::quiet_NaN(), 3, 4}, {1, 1, 2, 2});
  CHECK(std::isnan(max_pool2d(with_nan, 2, 2).item()));
}

TEST_CASE("gradcheck: bilinear and bicubic interpolation, align_corners both ways") {
  for (bool align : {false, true}) {
    INFO("align_corners " << align);
    CHECK_GRADS([=](const Inputs& in) { return interpolate_bilinear(in[0], 5, 7, align); }, {leaf({2, 2, 3, 4}, 1)});
    CHECK_GRADS([=](const Inputs& in) { return interpolate_bilinear(in[0], 2, 3, align); }, {leaf({1, 2, 5, 6}, 2)});
    CHECK_GRADS(
        [=](const Inputs& in) {
          return interpolate_bilinear(in[0].permute({0, 3, 1, 2}), 4, 4, align);
        },
        {leaf({1, 3, 3, 2}, 3)});
    CHECK_GRADS([=](const Inputs& in) { return interpolate_bicubic(in[0], 5, 6, align); }, {leaf({1, 2, 3, 4}, 4)});
    CHECK_GRADS([=](const Inputs& in) { return interpolate_bicubic(in[0], 3, 2, align); }, {leaf({1, 1, 6, 5}, 5)});
    CHECK_GRADS([=](const Inputs& in) { return interpolate_bicubic(in[0], 4, 5, align, 4.1 / 3, 5.1 / 3); },
                {leaf({1, 1, 3, 3}, 7)});  // DINOv2's scale factors (size + 0.1) / size
    CHECK_GRADS([=](const Inputs& in) { return interpolate_bicubic(in[0].transpose(2, 3), 4, 5, align); },
                {leaf({1, 2, 3, 3}, 6)});
  }
}

TEST_CASE("bilinear values as PyTorch: half-pixel centres clamped at 0, or aligned corners") {
  // align_corners = false, 2 -> 4: sources -0.25 (clamped to 0), 0.25, 0.75, 1.25 (past the last pixel).
  check_values(interpolate_bilinear(ramp2x2(), 4, 4, false), ramp_values({0, 0.25, 0.75, 1}));
  // align_corners = true, 2 -> 4: sources 0, 1/3, 2/3, 1.
  check_values(interpolate_bilinear(ramp2x2(), 4, 4, true), ramp_values({0, 1 / 3., 2 / 3., 1}));
  // One output with align_corners samples the first pixel; downsampling 4 -> 2 averages pairs.
  check_values(interpolate_bilinear(ramp2x2(), 1, 1, true), {1});
  check_values(interpolate_bilinear(arange(4).reshape({1, 1, 1, 4}), 1, 2, false), {0.5, 2.5});
  // A scale factor (1.6 for 4 -> 6) sets the step to 1 / 1.6 = 0.625 instead of 4 / 6.
  check_values(interpolate_bilinear(arange(4).reshape({1, 1, 1, 4}), 1, 6, false, 1.0, 1.6),
               {0, 0.4375, 1.0625, 1.6875, 2.3125, 2.9375});
  check_values(interpolate_bilinear(arange(4).reshape({1, 1, 1, 4}), 1, 6, true, 1.0, 1.6),  // ignored
               {0, 0.6, 1.2, 1.8, 2.4, 3});
}

TEST_CASE("bicubic values as PyTorch: A = -0.75, border indices clamped") {
  // align_corners = false, 2 -> 4 (PyTorch gives 0.68359375 at the corner).
  check_values(interpolate_bicubic(ramp2x2(), 4, 4, false),
               ramp_values({-0.10546875, 0.2265625, 0.7734375, 1.10546875}));
  // align_corners = true, 4 -> 3 on [0, 1, 4, 9]: sources 0, 1.5, 3; at 1.5 the weights are
  // (-0.09375, 0.59375, 0.59375, -0.09375).
  check_values(interpolate_bicubic(from_vector({0, 1, 4, 9}, {1, 1, 1, 4}), 1, 3, true), {0, 2.125, 9});
  // Same size, align_corners = false: the identity.
  Generator gen(4);
  Tensor x = randn({1, 2, 3, 5}, gen);
  check_values(interpolate_bicubic(x, 3, 5, false), x.to_doubles());
}

TEST_CASE("gradcheck: grid_sample with respect to input and grid, align_corners both ways") {
  for (bool align : {false, true}) {
    INFO("align_corners " << align);
    // Grid points up to 10% outside [-1, 1] exercise the zero padding.
    CHECK_GRADS([=](const Inputs& in) { return grid_sample(in[0], in[1], align); },
                {leaf({2, 2, 4, 5}, 1), leaf({2, 3, 2, 2}, 2, -1.1, 1.1)});
    CHECK_GRADS(
        [=](const Inputs& in) {
          return grid_sample(in[0].permute({0, 3, 1, 2}), in[1], align);
        },
        {leaf({1, 3, 4, 2}, 3), leaf({1, 2, 3, 2}, 4, -1.1, 1.1)});
  }
}

TEST_CASE("grid_sample values: the regular grids reproduce bilinear interpolation, outside is zero") {
  Generator gen(6);
  Tensor x = randn({1, 2, 4, 5}, gen);
  // align_corners = true: -1 and 1 are the corner pixel centres.
  auto corners = [](int64_t i, int64_t n) { return -1 + 2.0 * double(i) / double(n - 1); };
  check_values(grid_sample(x, regular_grid(7, 9, corners), true), interpolate_bilinear(x, 7, 9, true).to_doubles(),
               1e-5);
  // align_corners = false: -1 and 1 are the image's outer edges (downsampling: no clamping involved).
  auto edges = [](int64_t i, int64_t n) { return -1 + (2.0 * double(i) + 1) / double(n); };
  check_values(grid_sample(x, regular_grid(3, 2, edges), false), interpolate_bilinear(x, 3, 2, false).to_doubles(),
               1e-5);
  // A point half a pixel outside the corner sees a quarter of it; far outside or NaN gives 0.
  Tensor img = full({1, 1, 2, 2}, 8.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Tensor grid = from_vector({-2, -2, 5, 0, nan, 0}, {1, 1, 3, 2});
  check_values(grid_sample(img, grid, true), {2, 0, 0});
}

TEST_CASE("pooling and resampling reject bad shapes and arguments, naming the op and the shapes") {
  using Catch::Contains;
  const Tensor x = zeros({2, 3, 4, 4});
  CHECK_THROWS_AS(max_pool2d(zeros({3, 4, 4}), 2, 2), std::invalid_argument);
  CHECK_THROWS_WITH(max_pool2d(zeros({3, 4, 4}), 2, 2), Contains("max_pool2d") && Contains("[3, 4, 4]"));
  CHECK_THROWS_WITH(max_pool2d(x, 2, 2, 2), Contains("max_pool2d") && Contains("padding 2"));
  CHECK_THROWS_WITH(avg_pool2d(x, 5, 1), Contains("avg_pool2d: input [2, 3, 4, 4] is smaller than the window"));
  CHECK_THROWS_WITH(avg_pool2d(x, 2, 0), Contains("stride 0"));
  CHECK_THROWS_WITH(adaptive_avg_pool2d(x, 0, 2), Contains("adaptive_avg_pool2d: output size 0 x 2"));
  CHECK_THROWS_WITH(interpolate_bilinear(zeros({3, 4}), 2, 2, false),
                    Contains("interpolate_bilinear") && Contains("[3, 4]"));
  CHECK_THROWS_WITH(interpolate_bicubic(x, 2, -1, false), Contains("interpolate_bicubic: output size 2 x -1"));
  CHECK_THROWS_WITH(grid_sample(x, zeros({2, 3, 3, 3}), false), Contains("grid_sample") && Contains("[2, 3, 3, 3]"));
  CHECK_THROWS_WITH(grid_sample(x, zeros({1, 3, 3, 2}), false), Contains("[1, 3, 3, 2]"));
  CHECK_THROWS_WITH(grid_sample(x, zeros({2, 3, 3, 2}, DType::F64), false), Contains("dtypes differ"));
}
