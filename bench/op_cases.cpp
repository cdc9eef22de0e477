#include "bench/op_cases.h"

#include <cmath>
#include <functional>
#include <memory>
#include <stdexcept>
#include <vector>

#include "core/autograd.h"
#include "core/ops.h"
#include "core/random.h"
#include "nn/containers.h"
#include "nn/linear.h"
#include "nn/siren.h"
#include "nn/vit.h"

namespace rag6d::bench {

namespace {

using json = nlohmann::json;

// One case ready to run: its leaves (inputs and parameters that get gradients) and its forward.
struct Prepared {
  std::vector<Tensor> leaves;
  std::function<Tensor()> forward;
  bool scalar_output = false;  // the forward already is the loss (infonce)
};

Shape shape_at(const json& c, const char* key) { return c.at(key).get<Shape>(); }

Tensor leaf(const Shape& shape, uint64_t seed, double scale = 1) {
  Generator gen(seed);
  Tensor t = mul(randn(shape, gen), scale).detach();
  t.requires_grad_();
  return t;
}

Prepared prepare_matmul(const json& c) {
  Tensor a = leaf(shape_at(c, "a"), 1), b = leaf(shape_at(c, "b"), 2);
  return {{a, b}, [=] { return matmul(a, b); }};
}

Prepared prepare_conv(const json& c, bool one_d) {
  Tensor x = leaf(shape_at(c, "x"), 1), w = leaf(shape_at(c, "w"), 2, 0.05);
  const int stride = c.value("stride", 1), pad = c.value("pad", 0), groups = c.value("groups", 1);
  if (one_d) return {{x, w}, [=] { return conv1d(x, w, Tensor(), stride, pad, 1, groups); }};
  return {{x, w}, [=] { return conv2d(x, w, Tensor(), Conv2dOptions::square(stride, pad, 1, groups)); }};
}

Prepared prepare_attention(const json& c) {
  const Shape ks = shape_at(c, "k");
  Tensor q = leaf(shape_at(c, "q"), 1), k = leaf(ks, 2), v = leaf(ks, 3);
  return {{q, k, v}, [=] { return scaled_dot_product_attention(q, k, v); }};
}

Prepared prepare_vit_block(const json& c) {
  const Shape xs = shape_at(c, "x");
  auto block =
      std::make_shared<nn::VitBlock>(xs.back(), c.at("heads").get<int64_t>(), c.at("mlp_ratio").get<double>(), 1.0);
  Tensor x = leaf(xs, 1);
  std::vector<Tensor> leaves = block->parameters();
  leaves.push_back(x);
  return {leaves, [=] { return block->forward(x); }};
}

Prepared prepare_layernorm(const json& c) {
  const Shape xs = shape_at(c, "x");
  Tensor x = leaf(xs, 1), w = leaf({xs.back()}, 2), b = leaf({xs.back()}, 3);
  return {{x, w, b}, [=] { return layer_norm(x, w, b); }};
}

// Sine layers for every width but the last, then a linear layer (models/key_model's Sirens).
Prepared prepare_siren(const json& c) {
  const Shape xs = shape_at(c, "x");
  const std::vector<int64_t> widths = c.at("widths").get<std::vector<int64_t>>();
  if (widths.empty()) throw std::runtime_error("\"widths\" is empty");
  const double omega0 = c.value("omega0", 30.0);
  auto net = std::make_shared<nn::Sequential>();
  int64_t in = xs.back();
  for (size_t i = 0; i + 1 < widths.size(); ++i) {
    net->push_back(std::make_shared<nn::SineLayer>(in, widths[i], i == 0, omega0));
    in = widths[i];
  }
  net->push_back(std::make_shared<nn::Linear>(in, widths.back()));
  Tensor x = leaf(xs, 1);
  std::vector<Tensor> leaves = net->parameters();
  leaves.push_back(x);
  return {leaves, [=] { return net->forward(x); }};
}

// logits (B Nq, Nk) = q k^T per batch; cross-entropy with the positive at key 0.
Prepared prepare_infonce(const json& c) {
  const Shape qs = shape_at(c, "q"), ks = shape_at(c, "k");
  Tensor q = leaf(qs, 1, 0.1), k = leaf(ks, 2, 0.1);
  const std::vector<int64_t> target(qs[0] * qs[1], 0);
  return {{q, k}, [=] { return cross_entropy(matmul(q, k.transpose(1, 2)).reshape({-1, ks[1]}), target); }, true};
}

Prepared prepare_upsample(const json& c) {
  const Shape xs = shape_at(c, "x");
  const bool align = c.value("align_corners", false);
  Tensor x = leaf(xs, 1);
  return {{x}, [=] { return interpolate_bilinear(x, int(2 * xs[2]), int(2 * xs[3]), align); }};
}

Prepared prepare(const json& c) {
  const std::string op = c.at("op").get<std::string>();
  if (op == "matmul") return prepare_matmul(c);
  if (op == "conv2d" || op == "conv1d") return prepare_conv(c, op == "conv1d");
  if (op == "attention") return prepare_attention(c);
  if (op == "vit_block") return prepare_vit_block(c);
  if (op == "layernorm") return prepare_layernorm(c);
  if (op == "siren") return prepare_siren(c);
  if (op == "infonce") return prepare_infonce(c);
  if (op == "upsample_bilinear") return prepare_upsample(c);
  throw std::runtime_error("unknown op \"" + op +
                           "\" (expected matmul, conv2d, conv1d, attention, vit_block, layernorm, siren, infonce or "
                           "upsample_bilinear)");
}

}  // namespace

CaseResult run_case(const json& c, int repeat) {
  CaseResult r;
  r.name = c.value("name", std::string("(unnamed)"));
  Prepared p;
  try {
    p = prepare(c);
    r.backward = c.value("backward", false) && c.at("op") != "vit_block";  // vit_block is forward only
  } catch (const std::exception& e) {
    throw std::runtime_error("case \"" + r.name + "\": " + e.what());
  }
  {
    NoGradGuard no_grad;
    r.forward = time_runs(1, repeat, [&] { p.forward(); });
  }
  if (!r.backward) {
    r.total = r.forward;
    return r;
  }
  r.total = time_runs(1, repeat, [&] {
    for (Tensor& t : p.leaves) t.zero_grad();
    const Tensor out = p.forward();
    (p.scalar_output ? out : sum(out)).backward();
  });
  return r;
}

}  // namespace rag6d::bench
