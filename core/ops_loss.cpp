// Losses and dropout. Cross-entropy is one fused kernel pair (log-softmax + NLL) because it is the
// InfoNCE hot path: (16 x 2048) rows of 2049 logits; forward keeps only the per-row logsumexp.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/autograd.h"
#include "core/elementwise_map.h"
#include "core/fast_exp.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "core/random.h"

namespace rag6d {

namespace {

using Grads = std::vector<Tensor>;

// log(exp(first) + sum_j exp(x[j])) over a row of n logits and one more, `first` (-inf: none).
template <class T>
T row_logsumexp(const T* x, int64_t n, T first) {
  T m = first;
#pragma omp simd reduction(max : m)
  for (int64_t j = 0; j < n; ++j) m = x[j] > m ? x[j] : m;
  T sum = fast_exp(first - m);
#pragma omp simd reduction(+ : sum)
  for (int64_t j = 0; j < n; ++j) sum += fast_exp(x[j] - m);
  return m + std::log(sum);
}

// Returns sum_i (lse_i - target_logit(i)) and stores lse_i, the logsumexp of row i: C logits from
// `logits`, plus first[i] ahead of them when first is given.
template <class T, class TargetLogit>
double cross_entropy_forward(T* lse, const T* logits, const T* first, int64_t N, int64_t C, TargetLogit target_logit) {
  // Per-row losses, summed in row order afterwards: the total does not depend on the threads.
  std::vector<double> row_loss(N);
  parallel_for(N, 4 * C, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      lse[i] = row_logsumexp(logits + i * C, C, first ? first[i] : -std::numeric_limits<T>::infinity());
      row_loss[i] = lse[i] - target_logit(i);
    }
  });
  double total = 0;
  for (double l : row_loss) total += l;
  return total;
}

// dlogits = scale softmax(x) over each row, the lse of the forward given; the caller subtracts
// scale at the targets.
template <class T>
void softmax_times(T* dlogits, const T* logits, const T* lse, int64_t N, int64_t C, T scale) {
  parallel_for(N, 4 * C, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      const T* x = logits + i * C;
      T* d = dlogits + i * C;
      const T lse_i = lse[i];
#pragma omp simd
      for (int64_t j = 0; j < C; ++j) d[j] = fast_exp(x[j] - lse_i) * scale;
    }
  });
}

}  // namespace

Tensor cross_entropy(const Tensor& logits, const std::vector<int64_t>& target) {
  if (logits.dim() != 2 || logits.size(0) != static_cast<int64_t>(target.size()) || logits.size(0) == 0 ||
      logits.size(1) == 0)
    throw std::invalid_argument("cross_entropy: expected logits (N, C) with N, C > 0 and N targets, got " +
                                shape_str(logits.shape()) + " and " + std::to_string(target.size()) + " targets");
  const int64_t N = logits.size(0), C = logits.size(1);
  for (int64_t i = 0; i < N; ++i)
    if (target[i] < 0 || target[i] >= C)
      throw std::out_of_range("cross_entropy: target " + std::to_string(target[i]) + " of row " + std::to_string(i) +
                              " is not a class of logits " + shape_str(logits.shape()));
  const Tensor x = logits.detach().contiguous();
  Tensor lse = Tensor::empty({N}, x.dtype());
  double total = 0;
  dispatch(x.dtype(), [&](auto zero) {
    using T = decltype(zero);
    const T* px = x.data<T>();
    total =
        cross_entropy_forward<T>(lse.data<T>(), px, nullptr, N, C, [&](int64_t i) { return px[i * C + target[i]]; });
  });
  Tensor loss = scalar_tensor(total / N, x.dtype());
  if (!needs_grad({&logits})) return loss;
  SavedTensor sx(x), slse(lse);
  return record("cross_entropy", loss, {logits}, [=](const Tensor& g) {
    const Tensor& xv = sx.get("cross_entropy");
    Tensor d = Tensor::empty(xv.shape(), xv.dtype());
    dispatch(xv.dtype(), [&](auto zero) {
      using T = decltype(zero);
      const T scale = static_cast<T>(g.item() / N);
      T* pd = d.data<T>();
      softmax_times<T>(pd, xv.data<T>(), slse.get("cross_entropy").data<T>(), N, C, scale);
      for (int64_t i = 0; i < N; ++i) pd[i * C + target[i]] -= scale;
    });
    return Grads{d};
  });
}

Tensor infonce_cross_entropy(const Tensor& positive, const Tensor& negatives) {
  if (positive.dim() != 1 || negatives.dim() != 2 || negatives.size(0) != positive.size(0) || positive.size(0) == 0)
    throw std::invalid_argument("infonce_cross_entropy: expected positive (N) and negatives (N, M) with N > 0, got " +
                                shape_str(positive.shape()) + " and " + shape_str(negatives.shape()));
  require_same_dtype(positive, negatives, "infonce_cross_entropy");
  const int64_t N = negatives.size(0), M = negatives.size(1);
  const Tensor p = positive.detach().contiguous(), x = negatives.detach().contiguous();
  Tensor lse = Tensor::empty({N}, x.dtype());
  double total = 0;
  dispatch(x.dtype(), [&](auto zero) {
    using T = decltype(zero);
    const T* pp = p.data<T>();
    total = cross_entropy_forward<T>(lse.data<T>(), x.data<T>(), pp, N, M, [&](int64_t i) { return pp[i]; });
  });
  Tensor loss = scalar_tensor(total / N, x.dtype());
  if (!needs_grad({&positive, &negatives})) return loss;
  SavedTensor sp(p), sx(x), slse(lse);
  return record("infonce_cross_entropy", loss, {positive, negatives}, [=](const Tensor& g) {
    const char* op = "infonce_cross_entropy";
    const Tensor &pv = sp.get(op), &xv = sx.get(op), &lv = slse.get(op);
    Tensor dp = Tensor::empty(pv.shape(), pv.dtype()), dx = Tensor::empty(xv.shape(), xv.dtype());
    dispatch(xv.dtype(), [&](auto zero) {
      using T = decltype(zero);
      const T scale = static_cast<T>(g.item() / N);
      softmax_times<T>(dx.data<T>(), xv.data<T>(), lv.data<T>(), N, M, scale);
      const T *pp = pv.data<T>(), *pl = lv.data<T>();
      T* pdp = dp.data<T>();
      for (int64_t i = 0; i < N; ++i) pdp[i] = (fast_exp(pp[i] - pl[i]) - T(1)) * scale;
    });
    return Grads{dp, dx};
  });
}

Tensor l1_loss(const Tensor& prediction, const Tensor& target) {
  if (prediction.shape() != target.shape())
    throw std::invalid_argument("l1_loss: prediction " + shape_str(prediction.shape()) + " and target " +
                                shape_str(target.shape()) + " differ in shape");
  return mean(abs(sub(prediction, target)));
}

// Per element max(x, 0) - x t + log(1 + exp(-|x|)): equal to -t log s(x) - (1 - t) log(1 - s(x))
// without overflow for large |x|. Gradients: d/dx = s(x) - t, d/dt = -x.
Tensor bce_with_logits(const Tensor& logits, const Tensor& target) {
  if (logits.shape() != target.shape())
    throw std::invalid_argument("bce_with_logits: logits " + shape_str(logits.shape()) + " and target " +
                                shape_str(target.shape()) + " differ in shape");
  Tensor per_element = map_binary(logits, target, "bce_with_logits", [](auto x, auto t) {
    using T = decltype(x);
    return std::max(x, T(0)) - x * t + std::log1p(std::exp(-std::abs(x)));
  });
  if (needs_grad({&logits, &target})) {
    SavedTensor sx(logits), st(target);
    const bool gt = target.requires_grad();
    per_element = record("bce_with_logits", per_element, {logits, target}, [=](const Tensor& g) {
      const Tensor &x = sx.get("bce_with_logits"), &t = st.get("bce_with_logits");
      Tensor dx =
          mul(g, map_binary(x, t, "bce_with_logits", [](auto xv, auto tv) { return 1 / (1 + std::exp(-xv)) - tv; }));
      return Grads{dx, gt ? neg(mul(g, x)) : Tensor()};
    });
  }
  return mean(per_element);
}

Tensor dropout(const Tensor& x, double p, bool training, Generator& gen) {
  if (!(p >= 0 && p <= 1)) throw std::invalid_argument("dropout: probability " + std::to_string(p) + " not in [0, 1]");
  if (!training || p == 0) return x;
  // The mask holds 0 or 1 / (1 - p), so that the expected value of every element is unchanged.
  Tensor mask = Tensor::empty(x.shape(), x.dtype());
  dispatch(x.dtype(), [&](auto zero) {
    using T = decltype(zero);
    const T keep = p < 1 ? static_cast<T>(1 / (1 - p)) : T(0);
    T* m = mask.data<T>();
    for (int64_t i = 0; i < mask.numel(); ++i) m[i] = gen.uniform() < p ? T(0) : keep;
  });
  Tensor out = map_binary(x, mask, "dropout", [](auto a, auto b) { return a * b; });
  if (!needs_grad({&x})) return out;
  SavedTensor smask(mask);
  return record("dropout", out, {x}, [=](const Tensor& g) { return Grads{mul(g, smask.get("dropout"))}; });
}

}  // namespace rag6d
