// Layer, group and batch normalisation: argument checks and autograd nodes around the kernel pairs
// of core/kernels_norm.cpp. Layer norm is group norm with one group over the last dimension.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/autograd.h"
#include "core/elementwise_map.h"
#include "core/kernels_norm.h"
#include "core/ops.h"

namespace rag6d {

namespace {

using Grads = std::vector<Tensor>;

// An optional per-channel parameter must be (C) of x's dtype.
void check_channel_param(const char* op, const char* what, const Tensor& p, int64_t channels, const Tensor& x) {
  if (!p.defined()) return;
  if (p.dim() != 1 || p.size(0) != channels)
    throw std::invalid_argument(std::string(op) + ": " + what + " of shape " + shape_str(p.shape()) +
                                " does not match " + std::to_string(channels) + " channels of input " +
                                shape_str(x.shape()));
  require_same_dtype(x, p, op);
}

Tensor contiguous_or_none(const Tensor& t) { return t.defined() ? t.detach().contiguous() : Tensor(); }

template <class T>
const T* ptr(const Tensor& t) {
  return t.defined() ? t.data<T>() : nullptr;
}

// Allocates t when the gradient is wanted and returns its data; null (not computed) otherwise.
template <class T>
T* gradient_buffer(bool wanted, Tensor& t, const Shape& shape, DType dtype) {
  if (!wanted) return nullptr;
  t = Tensor::empty(shape, dtype);
  return t.data<T>();
}

// The autograd node of a normalisation y of x with weight and bias of `channels` values that saved
// the contiguous x and weight and the mean and rstd of each statistic: kernel(T{}, dx, dweight,
// dbias, dy, x, weight, mean, rstd) fills the wanted gradients (a null pointer: not wanted).
template <class Kernel>
Tensor record_normalisation(const char* op, const Tensor& y, const Tensor& x, const Tensor& weight, const Tensor& bias,
                            int64_t channels, const Tensor& xc, const Tensor& wc, const Tensor& mean,
                            const Tensor& rstd, Kernel kernel) {
  if (!needs_grad({&x, &weight, &bias})) return y;
  SavedTensor sx(xc), sw(wc), smean(mean), srstd(rstd);
  const bool gx = x.requires_grad(), gw = weight.defined() && weight.requires_grad(),
             gb = bias.defined() && bias.requires_grad();
  const Shape x_shape = x.shape(), c_shape = {channels};
  return record(op, y, {x, weight, bias}, [=](const Tensor& g) {
    const Tensor dy = g.contiguous();
    Tensor dx, dw, db;
    dispatch(dy.dtype(), [&](auto zero) {
      using T = decltype(zero);
      kernel(zero, gradient_buffer<T>(gx, dx, x_shape, dy.dtype()), gradient_buffer<T>(gw, dw, c_shape, dy.dtype()),
             gradient_buffer<T>(gb, db, c_shape, dy.dtype()), static_cast<const T*>(dy.data<T>()),
             static_cast<const T*>(sx.get(op).data<T>()), static_cast<const T*>(ptr<T>(sw.get(op))),
             static_cast<const T*>(smean.get(op).data<T>()), static_cast<const T*>(srstd.get(op).data<T>()));
    });
    return Grads{dx, dw, db};
  });
}

Tensor normalize_groups(const char* op, const Tensor& x, const Tensor& weight, const Tensor& bias, NormLayout l,
                        int64_t groups, double eps) {
  const Tensor xc = x.detach().contiguous(), wc = contiguous_or_none(weight), bc = contiguous_or_none(bias);
  Tensor y = Tensor::empty(x.shape(), x.dtype());
  Tensor mean = Tensor::empty({l.A * groups}, x.dtype()), rstd = Tensor::empty({l.A * groups}, x.dtype());
  dispatch(x.dtype(), [&](auto zero) {
    using T = decltype(zero);
    group_norm_forward<T>(y.data<T>(), mean.data<T>(), rstd.data<T>(), xc.data<T>(), ptr<T>(wc), ptr<T>(bc), l, groups,
                          static_cast<T>(eps));
  });
  return record_normalisation(
      op, y, x, weight, bias, l.C, xc, wc, mean, rstd,
      [=](auto, auto* dx, auto* dw, auto* db, auto... saved) { group_norm_backward(dx, dw, db, saved..., l, groups); });
}

NormLayout channel_layout(const char* op, const Tensor& x) {
  if (x.dim() < 2)
    throw std::invalid_argument(std::string(op) + ": expected input (N, C, ...), got " + shape_str(x.shape()));
  const int64_t n = x.size(0), c = x.size(1);
  return {n, c, n * c > 0 ? x.numel() / (n * c) : 0};
}

// The layout of a batch norm's input, after checking its per-channel tensors.
NormLayout batch_norm_layout(const char* op, const Tensor& x, const Tensor& weight, const Tensor& bias,
                             const Tensor& running_mean, const Tensor& running_var) {
  const NormLayout l = channel_layout(op, x);
  check_channel_param(op, "weight", weight, l.C, x);
  check_channel_param(op, "bias", bias, l.C, x);
  check_channel_param(op, "running_mean", running_mean, l.C, x);
  check_channel_param(op, "running_var", running_var, l.C, x);
  return l;
}

// PyTorch's update: running = (1 - momentum) running + momentum batch, with the unbiased variance.
template <class T>
void update_running_stats(Tensor& running_mean, Tensor& running_var, const T* mean, const T* var, int64_t count,
                          double momentum) {
  const double unbiased = static_cast<double>(count) / (count - 1);
  for (Tensor* buffer : {&running_mean, &running_var}) {
    if (!buffer->defined()) continue;
    T* p = buffer->data<T>();
    const int64_t stride = buffer->strides()[0];
    const bool is_mean = buffer == &running_mean;
    for (int64_t c = 0; c < buffer->size(0); ++c) {
      const double batch = is_mean ? mean[c] : var[c] * unbiased;
      p[c * stride] = static_cast<T>((1 - momentum) * p[c * stride] + momentum * batch);
    }
    ++buffer->storage()->version;
  }
}

}  // namespace

Tensor layer_norm(const Tensor& x, const Tensor& weight, const Tensor& bias, double eps) {
  if (x.dim() < 1) throw std::invalid_argument("layer_norm: input must have at least one dimension");
  const int64_t c = x.size(-1);
  check_channel_param("layer_norm", "weight", weight, c, x);
  check_channel_param("layer_norm", "bias", bias, c, x);
  return normalize_groups("layer_norm", x, weight, bias, {c > 0 ? x.numel() / c : 0, c, 1}, 1, eps);
}

Tensor group_norm(const Tensor& x, int groups, const Tensor& weight, const Tensor& bias, double eps) {
  const NormLayout l = channel_layout("group_norm", x);
  if (groups <= 0 || l.C % groups != 0)
    throw std::invalid_argument("group_norm: " + std::to_string(l.C) + " channels of input " + shape_str(x.shape()) +
                                " are not divisible into " + std::to_string(groups) + " groups");
  check_channel_param("group_norm", "weight", weight, l.C, x);
  check_channel_param("group_norm", "bias", bias, l.C, x);
  return normalize_groups("group_norm", x, weight, bias, l, groups, eps);
}

Tensor batch_norm(const Tensor& x, Tensor running_mean, Tensor running_var, const Tensor& weight, const Tensor& bias,
                  bool training, double momentum, double eps) {
  const char* op = "batch_norm";
  const NormLayout l = batch_norm_layout(op, x, weight, bias, running_mean, running_var);
  if (!training && !(running_mean.defined() && running_var.defined()))
    throw std::invalid_argument("batch_norm: eval mode needs running_mean and running_var");
  if (training && l.A * l.S <= 1)
    throw std::invalid_argument("batch_norm: training needs more than one value per channel, got input " +
                                shape_str(x.shape()));

  const Tensor xc = x.detach().contiguous(), wc = contiguous_or_none(weight), bc = contiguous_or_none(bias);
  Tensor mean, rstd = Tensor::empty({l.C}, x.dtype()), y = Tensor::empty(x.shape(), x.dtype());
  dispatch(x.dtype(), [&](auto zero) {
    using T = decltype(zero);
    Tensor var;
    if (training) {
      mean = Tensor::empty({l.C}, x.dtype());
      var = Tensor::empty({l.C}, x.dtype());
      batch_norm_stats<T>(mean.data<T>(), var.data<T>(), xc.data<T>(), l);
      update_running_stats<T>(running_mean, running_var, mean.data<T>(), var.data<T>(), l.A * l.S, momentum);
    } else {  // copies: later in-place updates of the buffers must not change what backward uses
      mean = running_mean.detach().clone();
      var = running_var.detach().contiguous();
    }
    const T* v = var.data<T>();
    T* rs = rstd.data<T>();
    for (int64_t c = 0; c < l.C; ++c) rs[c] = static_cast<T>(1 / std::sqrt(v[c] + eps));
    batch_norm_forward<T>(y.data<T>(), xc.data<T>(), mean.data<T>(), rs, ptr<T>(wc), ptr<T>(bc), l);
  });
  return record_normalisation(op, y, x, weight, bias, l.C, xc, wc, mean, rstd,
                              [=](auto, auto* dx, auto* dw, auto* db, auto... saved) {
                                batch_norm_backward(dx, dw, db, saved..., l, training);
                              });
}

Tensor sync_batch_norm(const Tensor& x, Tensor running_mean, Tensor running_var, const Tensor& weight,
                       const Tensor& bias, const AllSum& all_sum, double momentum, double eps) {
  const char* op = "sync_batch_norm";
  const NormLayout l = batch_norm_layout(op, x, weight, bias, running_mean, running_var);

  const Tensor xc = x.detach().contiguous(), wc = contiguous_or_none(weight), bc = contiguous_or_none(bias);
  Tensor mean = Tensor::empty({l.C}, x.dtype()), rstd = Tensor::empty({l.C}, x.dtype()),
         y = Tensor::empty(x.shape(), x.dtype());
  double count = 0;  // values per channel in the whole batch
  dispatch(x.dtype(), [&](auto zero) {
    using T = decltype(zero);
    // This part's mean and variance become whole-batch sums of x and x^2 (in double, so that the
    // variance E[x^2] - E[x]^2 keeps float precision).
    std::vector<T> part_mean(l.C), part_var(l.C);
    batch_norm_stats<T>(part_mean.data(), part_var.data(), xc.data<T>(), l);
    const double n = static_cast<double>(l.A * l.S);
    std::vector<double> sums(1 + 2 * l.C);
    sums[0] = n;
    for (int64_t c = 0; c < l.C; ++c) {
      sums[1 + c] = n * part_mean[c];
      sums[1 + l.C + c] = n * (part_var[c] + static_cast<double>(part_mean[c]) * part_mean[c]);
    }
    all_sum(sums.data(), static_cast<int64_t>(sums.size()));
    count = sums[0];
    if (count <= 1)
      throw std::invalid_argument("sync_batch_norm: training needs more than one value per channel in the whole batch");
    std::vector<T> var(l.C);
    T* m = mean.data<T>();
    T* rs = rstd.data<T>();
    for (int64_t c = 0; c < l.C; ++c) {
      const double mu = sums[1 + c] / count, v = std::max(0.0, sums[1 + l.C + c] / count - mu * mu);
      m[c] = static_cast<T>(mu);
      var[c] = static_cast<T>(v);
      rs[c] = static_cast<T>(1 / std::sqrt(v + eps));
    }
    update_running_stats<T>(running_mean, running_var, m, var.data(), static_cast<int64_t>(count), momentum);
    batch_norm_forward<T>(y.data<T>(), xc.data<T>(), m, rs, ptr<T>(wc), ptr<T>(bc), l);
  });
  return record_normalisation(op, y, x, weight, bias, l.C, xc, wc, mean, rstd,
                              [=](auto zero, auto* dx, auto* dw, auto* db, const auto* dy, const auto* xs,
                                  const auto* w, const auto* m, const auto* rs) {
                                using T = decltype(zero);
                                // This part's sums of dy and dy xhat: the bias and weight gradients, and (summed over
                                // the processes) the mean terms of dx.
                                std::vector<T> sum_dy(l.C), sum_dy_xhat(l.C);
                                batch_norm_backward<T>(nullptr, sum_dy_xhat.data(), sum_dy.data(), dy, xs, w, m, rs, l,
                                                       false);
                                if (dw) std::copy(sum_dy_xhat.begin(), sum_dy_xhat.end(), dw);
                                if (db) std::copy(sum_dy.begin(), sum_dy.end(), db);
                                if (!dx) return;
                                std::vector<double> sums(sum_dy.begin(), sum_dy.end());
                                sums.insert(sums.end(), sum_dy_xhat.begin(), sum_dy_xhat.end());
                                all_sum(sums.data(), static_cast<int64_t>(sums.size()));
                                std::vector<T> mean_dy(l.C), mean_dy_xhat(l.C);
                                for (int64_t c = 0; c < l.C; ++c) {
                                  mean_dy[c] = static_cast<T>(sums[c] / count);
                                  mean_dy_xhat[c] = static_cast<T>(sums[l.C + c] / count);
                                }
                                batch_norm_input_grad<T>(dx, dy, xs, w, m, rs, mean_dy.data(), mean_dy_xhat.data(), l);
                              });
}

}  // namespace rag6d
