// Pooling kernels: plain loops over windows, parallel over planes (each plane is independent, so
// the scatter of the backward passes needs no synchronisation).
#include "core/kernels_pool.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"

namespace rag6d {

PoolAxis sliding_pool_axis(int64_t in, int64_t out, int64_t kernel, int64_t stride, int64_t pad) {
  PoolAxis a;
  for (int64_t i = 0; i < out; ++i) {
    const int64_t begin = i * stride - pad;
    a.start.push_back(std::max<int64_t>(begin, 0));
    a.end.push_back(std::min(begin + kernel, in));
    a.divisor.push_back(kernel);
  }
  return a;
}

PoolAxis adaptive_pool_axis(int64_t in, int64_t out) {
  PoolAxis a;
  for (int64_t i = 0; i < out; ++i) {
    a.start.push_back(i * in / out);
    a.end.push_back(((i + 1) * in + out - 1) / out);
    a.divisor.push_back(a.end.back() - a.start.back());
  }
  return a;
}

template <class T>
void max_pool2d_forward(const PoolGeometry& g, const T* x, T* y, int32_t* argmax) {
  const int64_t HW = g.height * g.width, OHW = g.out_size(), OW = g.cols.size();
  parallel_for(g.planes, std::max<int64_t>(OHW * 4, HW), [&](int64_t begin, int64_t end) {
    for (int64_t p = begin; p < end; ++p) {
      const T* in = x + p * HW;
      for (int64_t oh = 0; oh < g.rows.size(); ++oh)
        for (int64_t ow = 0; ow < OW; ++ow) {
          int64_t best = g.rows.start[oh] * g.width + g.cols.start[ow];
          for (int64_t ih = g.rows.start[oh]; ih < g.rows.end[oh]; ++ih)
            for (int64_t iw = g.cols.start[ow]; iw < g.cols.end[ow]; ++iw) {
              const T v = in[ih * g.width + iw];
              if (v > in[best] || std::isnan(v)) best = ih * g.width + iw;
            }
          y[p * OHW + oh * OW + ow] = in[best];
          argmax[p * OHW + oh * OW + ow] = static_cast<int32_t>(best);
        }
    }
  });
}

template <class T>
void max_pool2d_backward(const PoolGeometry& g, const T* dy, const int32_t* argmax, T* dx) {
  const int64_t HW = g.height * g.width, OHW = g.out_size();
  parallel_for(g.planes, std::max<int64_t>(OHW * 4, HW), [&](int64_t begin, int64_t end) {
    for (int64_t p = begin; p < end; ++p) {
      T* grad = dx + p * HW;
      std::fill_n(grad, HW, T(0));
      for (int64_t o = 0; o < OHW; ++o) grad[argmax[p * OHW + o]] += dy[p * OHW + o];
    }
  });
}

template <class T>
void avg_pool2d_forward(const PoolGeometry& g, const T* x, T* y) {
  const int64_t HW = g.height * g.width, OHW = g.out_size(), OW = g.cols.size();
  parallel_for(g.planes, std::max<int64_t>(OHW * 4, HW), [&](int64_t begin, int64_t end) {
    for (int64_t p = begin; p < end; ++p) {
      const T* in = x + p * HW;
      for (int64_t oh = 0; oh < g.rows.size(); ++oh)
        for (int64_t ow = 0; ow < OW; ++ow) {
          T s = 0;
          for (int64_t ih = g.rows.start[oh]; ih < g.rows.end[oh]; ++ih)
            for (int64_t iw = g.cols.start[ow]; iw < g.cols.end[ow]; ++iw) s += in[ih * g.width + iw];
          y[p * OHW + oh * OW + ow] = s / T(g.rows.divisor[oh] * g.cols.divisor[ow]);
        }
    }
  });
}

template <class T>
void avg_pool2d_backward(const PoolGeometry& g, const T* dy, T* dx) {
  const int64_t HW = g.height * g.width, OHW = g.out_size(), OW = g.cols.size();
  parallel_for(g.planes, std::max<int64_t>(OHW * 4, HW), [&](int64_t begin, int64_t end) {
    for (int64_t p = begin; p < end; ++p) {
      T* grad = dx + p * HW;
      std::fill_n(grad, HW, T(0));
      for (int64_t oh = 0; oh < g.rows.size(); ++oh)
        for (int64_t ow = 0; ow < OW; ++ow) {
          const T share = dy[p * OHW + oh * OW + ow] / T(g.rows.divisor[oh] * g.cols.divisor[ow]);
          for (int64_t ih = g.rows.start[oh]; ih < g.rows.end[oh]; ++ih)
            for (int64_t iw = g.cols.start[ow]; iw < g.cols.end[ow]; ++iw) grad[ih * g.width + iw] += share;
        }
    }
  });
}

#define RAG6D_INSTANTIATE(T)                                                               \
  template void max_pool2d_forward<T>(const PoolGeometry&, const T*, T*, int32_t*);        \
  template void max_pool2d_backward<T>(const PoolGeometry&, const T*, const int32_t*, T*); \
  template void avg_pool2d_forward<T>(const PoolGeometry&, const T*, T*);                  \
  template void avg_pool2d_backward<T>(const PoolGeometry&, const T*, T*);
RAG6D_INSTANTIATE(float)
RAG6D_INSTANTIATE(double)
#undef RAG6D_INSTANTIATE

}  // namespace rag6d
