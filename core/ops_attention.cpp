// Scaled-dot-product attention: checks and the autograd node around the fused kernels of
// core/kernels_attention.cpp. Backward keeps only q, k, v, the output and the per-row logsumexp.
#include <cmath>
#include <stdexcept>

#include "core/autograd.h"
#include "core/elementwise_map.h"
#include "core/kernels_attention.h"
#include "core/ops.h"

namespace rag6d {

namespace {

using Grads = std::vector<Tensor>;

void check_attention(const Tensor& q, const Tensor& k, const Tensor& v) {
  const char* expected = "expected q (B, H, Lq, D), k and v (B, H, Lk, D)";
  if (q.dim() != 4 || k.dim() != 4 || v.dim() != 4 || k.shape() != v.shape() || q.size(0) != k.size(0) ||
      q.size(1) != k.size(1) || q.size(3) != k.size(3))
    throw std::invalid_argument(std::string("scaled_dot_product_attention: ") + expected + ", got q " +
                                shape_str(q.shape()) + ", k " + shape_str(k.shape()) + ", v " + shape_str(v.shape()));
  if (k.size(2) == 0)
    throw std::invalid_argument("scaled_dot_product_attention: no keys (k " + shape_str(k.shape()) + ")");
  require_same_dtype(q, k, "scaled_dot_product_attention");
  require_same_dtype(q, v, "scaled_dot_product_attention");
}

// t itself when its heads are row-major matrices (unit stride along D), else a contiguous copy.
Tensor heads_layout(const Tensor& t) {
  const int64_t L = t.size(2), D = t.size(3), sl = t.strides()[2];
  const bool rows_ok = (t.strides()[3] == 1 || D == 1) && (sl >= D || L == 1);
  return rows_ok ? t.detach() : t.detach().contiguous();
}

template <class T>
HeadsView<const T> heads_view(const Tensor& t) {
  return {t.data<T>(), t.strides()[0], t.strides()[1], t.size(2) == 1 ? t.size(3) : t.strides()[2]};
}

}  // namespace

Tensor scaled_dot_product_attention(const Tensor& q, const Tensor& k, const Tensor& v, double scale) {
  check_attention(q, k, v);
  const AttentionShape s{q.size(0), q.size(1), q.size(2), k.size(2), q.size(3)};
  if (scale <= 0) scale = 1 / std::sqrt(static_cast<double>(s.D));
  const Tensor qh = heads_layout(q), kh = heads_layout(k), vh = heads_layout(v);
  Tensor out = Tensor::empty(q.shape(), q.dtype()), lse = Tensor::empty({s.B, s.H, s.Lq}, q.dtype());
  dispatch(q.dtype(), [&](auto zero) {
    using T = decltype(zero);
    attention_forward<T>(out.data<T>(), lse.data<T>(), heads_view<T>(qh), heads_view<T>(kh), heads_view<T>(vh), s,
                         static_cast<T>(scale));
  });
  if (!needs_grad({&q, &k, &v})) return out;
  const char* op = "scaled_dot_product_attention";
  SavedTensor sq(qh), sk(kh), sv(vh), so(out), slse(lse);
  return record(op, out, {q, k, v}, [=](const Tensor& g) {
    const Tensor dout = heads_layout(g), &qv = sq.get(op), &kv = sk.get(op), &vv = sv.get(op);
    Tensor dq = Tensor::empty(qv.shape(), qv.dtype()), dk = Tensor::empty(kv.shape(), kv.dtype()),
           dv = Tensor::empty(vv.shape(), vv.dtype());
    dispatch(qv.dtype(), [&](auto zero) {
      using T = decltype(zero);
      attention_backward<T>(dq.data<T>(), dk.data<T>(), dv.data<T>(), heads_view<T>(dout), so.get(op).data<T>(),
                            slse.get(op).data<T>(), heads_view<T>(qv), heads_view<T>(kv), heads_view<T>(vv), s,
                            static_cast<T>(scale));
    });
    return Grads{dq, dk, dv};
  });
}

}  // namespace rag6d
