// Elementwise ops. Binary ops broadcast; their gradients are returned at the output's shape and
// the autograd engine sums them back to each input's shape (core/autograd.cpp, sum_to_shape).
#include <cmath>

#include "core/autograd.h"
#include "core/elementwise_map.h"
#include "core/fast_erf.h"
#include "core/fast_exp.h"
#include "core/fast_sincos.h"
#include "core/ops.h"

namespace rag6d {

Shape broadcast_shapes(const Shape& a, const Shape& b, const char* op) {
  const size_t rank = std::max(a.size(), b.size());
  Shape out(rank);
  for (size_t i = 0; i < rank; ++i) {
    const int64_t da = i < rank - a.size() ? 1 : a[i - (rank - a.size())];
    const int64_t db = i < rank - b.size() ? 1 : b[i - (rank - b.size())];
    if (da != db && da != 1 && db != 1)
      throw std::invalid_argument(std::string(op) + ": shapes " + shape_str(a) + " and " + shape_str(b) +
                                  " do not broadcast");
    out[i] = da == 1 ? db : da;
  }
  return out;
}

using Grads = std::vector<Tensor>;

// ---- binary

Tensor add(const Tensor& a, const Tensor& b) {
  Tensor out = map_binary(a, b, "add", [](auto x, auto y) { return x + y; });
  return record("add", out, {a, b}, [](const Tensor& g) { return Grads{g, g}; });
}

Tensor sub(const Tensor& a, const Tensor& b) {
  Tensor out = map_binary(a, b, "sub", [](auto x, auto y) { return x - y; });
  return record("sub", out, {a, b}, [](const Tensor& g) { return Grads{g, neg(g)}; });
}

Tensor mul(const Tensor& a, const Tensor& b) {
  Tensor out = map_binary(a, b, "mul", [](auto x, auto y) { return x * y; });
  if (!needs_grad({&a, &b})) return out;
  SavedTensor sa(a), sb(b);
  const bool ga = a.requires_grad(), gb = b.requires_grad();
  return record("mul", out, {a, b}, [=](const Tensor& g) {
    return Grads{ga ? mul(g, sb.get("mul")) : Tensor(), gb ? mul(g, sa.get("mul")) : Tensor()};
  });
}

Tensor div(const Tensor& a, const Tensor& b) {
  Tensor out = map_binary(a, b, "div", [](auto x, auto y) { return x / y; });
  if (!needs_grad({&a, &b})) return out;
  SavedTensor sa(a), sb(b);
  const bool gb = b.requires_grad();
  return record("div", out, {a, b}, [=](const Tensor& g) {
    const Tensor& bv = sb.get("div");
    Tensor ga = div(g, bv);
    Tensor gbv = gb ? neg(mul(ga, div(sa.get("div"), bv))) : Tensor();
    return Grads{ga, gbv};
  });
}

Tensor pow(const Tensor& a, const Tensor& b) {
  Tensor out = map_binary(a, b, "pow", [](auto x, auto y) { return std::pow(x, y); });
  if (!needs_grad({&a, &b})) return out;
  SavedTensor sa(a), sb(b), so(out);
  const bool gb = b.requires_grad();
  return record("pow", out, {a, b}, [=](const Tensor& g) {
    const Tensor &av = sa.get("pow"), &bv = sb.get("pow");
    // d/da a^b = b a^(b-1); d/db a^b = a^b log a (defined as 0 where a^b is 0)
    Tensor ga = mul(g, map_binary(av, bv, "pow", [](auto x, auto y) { return y * std::pow(x, y - 1); }));
    Tensor gbv = gb ? mul(g, map_binary(so.get("pow"), av, "pow",
                                        [](auto p, auto x) { return p == 0 ? decltype(p)(0) : p * std::log(x); }))
                    : Tensor();
    return Grads{ga, gbv};
  });
}

Tensor maximum(const Tensor& a, const Tensor& b) {
  Tensor out = map_binary(a, b, "maximum", [](auto x, auto y) { return x >= y ? x : y; });
  if (!needs_grad({&a, &b})) return out;
  SavedTensor sa(a), sb(b);
  return record("maximum", out, {a, b}, [=](const Tensor& g) {
    Tensor a_wins = map_binary(sa.get("maximum"), sb.get("maximum"), "maximum",
                               [](auto x, auto y) { return decltype(x)(x >= y ? 1 : 0); });
    return Grads{mul(g, a_wins), sub(g, mul(g, a_wins))};
  });
}

// ---- with a scalar

Tensor add(const Tensor& a, double b) {
  Tensor out = map_unary(a, [b](auto x) { return x + decltype(x)(b); });
  return record("add_scalar", out, {a}, [](const Tensor& g) { return Grads{g}; });
}

Tensor mul(const Tensor& a, double b) {
  Tensor out = map_unary(a, [b](auto x) { return x * decltype(x)(b); });
  return record("mul_scalar", out, {a}, [b](const Tensor& g) { return Grads{mul(g, b)}; });
}

Tensor pow(const Tensor& a, double e) {
  Tensor out = map_unary(a, [e](auto x) { return std::pow(x, decltype(x)(e)); });
  if (!needs_grad({&a})) return out;
  SavedTensor sa(a);
  return record("pow_scalar", out, {a}, [=](const Tensor& g) {
    return Grads{map_binary(sa.get("pow"), g, "pow",
                            [e](auto x, auto gv) { return gv * decltype(x)(e) * std::pow(x, decltype(x)(e - 1)); })};
  });
}

Tensor neg(const Tensor& a) {
  Tensor out = map_unary(a, [](auto x) { return -x; });
  return record("neg", out, {a}, [](const Tensor& g) { return Grads{neg(g)}; });
}

// ---- unary. `local` is the derivative as a function of (input, output), fused with the
// incoming gradient in one pass.

namespace {
template <class Forward, class Derivative>
Tensor unary_op(const char* name, const Tensor& a, Forward&& forward, Derivative&& derivative, bool save_input) {
  Tensor out = map_unary(a, forward);
  if (!needs_grad({&a})) return out;
  SavedTensor saved(save_input ? a : out);
  return record(name, out, {a}, [saved, name, derivative](const Tensor& g) {
    return Grads{map_binary(saved.get(name), g, name, [&](auto v, auto gv) { return gv * derivative(v); })};
  });
}

template <class T>
T normal_cdf(T x) {
  return T(0.5) * (T(1) + fast_erf(x * T(M_SQRT1_2)));
}
}  // namespace

Tensor exp(const Tensor& a) {
  return unary_op(
      "exp", a, [](auto x) { return std::exp(x); }, [](auto y) { return y; }, false);
}
Tensor log(const Tensor& a) {
  return unary_op(
      "log", a, [](auto x) { return std::log(x); }, [](auto x) { return 1 / x; }, true);
}
Tensor sqrt(const Tensor& a) {
  return unary_op(
      "sqrt", a, [](auto x) { return std::sqrt(x); }, [](auto y) { return decltype(y)(0.5) / y; }, false);
}
Tensor abs(const Tensor& a) {
  return unary_op(
      "abs", a, [](auto x) { return std::abs(x); }, [](auto x) { return decltype(x)(x > 0 ? 1 : (x < 0 ? -1 : 0)); },
      true);
}
Tensor sin(const Tensor& a) {
  return unary_op(
      "sin", a, [](auto x) { return fast_sin(x); }, [](auto x) { return fast_cos(x); }, true);
}
Tensor cos(const Tensor& a) {
  return unary_op(
      "cos", a, [](auto x) { return fast_cos(x); }, [](auto x) { return -fast_sin(x); }, true);
}
Tensor tanh(const Tensor& a) {
  return unary_op(
      "tanh", a, [](auto x) { return std::tanh(x); }, [](auto y) { return 1 - y * y; }, false);
}
Tensor sigmoid(const Tensor& a) {
  return unary_op(
      "sigmoid", a, [](auto x) { return 1 / (1 + fast_exp(-x)); }, [](auto y) { return y * (1 - y); }, false);
}
Tensor relu(const Tensor& a) {
  return unary_op(
      "relu", a, [](auto x) { return x > 0 ? x : decltype(x)(0); }, [](auto y) { return decltype(y)(y > 0 ? 1 : 0); },
      false);
}
Tensor gelu(const Tensor& a) {
  return unary_op(
      "gelu", a, [](auto x) { return x * normal_cdf(x); },
      [](auto x) {
        using T = decltype(x);
        const T pdf = fast_exp(T(-0.5) * x * x) * T(0.3989422804014327);  // 1/sqrt(2 pi)
        return normal_cdf(x) + x * pdf;
      },
      true);
}
Tensor softplus(const Tensor& a, double beta, double threshold) {
  return unary_op(
      "softplus", a,
      [=](auto x) {
        using T = decltype(x);
        const T bx = T(beta) * x;
        return bx > T(threshold) ? x : std::log1p(std::exp(bx)) / T(beta);
      },
      [=](auto x) {
        using T = decltype(x);
        const T bx = T(beta) * x;
        return bx > T(threshold) ? T(1) : 1 / (1 + std::exp(-bx));
      },
      true);
}
Tensor clamp(const Tensor& a, double lo, double hi) {
  return unary_op(
      "clamp", a, [=](auto x) { return std::min(std::max(x, decltype(x)(lo)), decltype(x)(hi)); },
      [=](auto x) { return decltype(x)(x >= lo && x <= hi ? 1 : 0); }, true);
}

}  // namespace rag6d
