#pragma once
// Internal: how the convolution kernels (core/kernels_conv.cpp, core/kernels_conv_winograd.cpp)
// share out their work items and keep per-thread scratch buffers.
#include <cstdint>
#include <vector>

#include "core/kernels_conv.h"
#include "core/parallel.h"

namespace rag6d::conv_work {

constexpr int64_t kTileBytes = 1 << 20;     // a work item's scratch: half of a 2 MB L2
constexpr int64_t kParallelMacs = 1 << 18;  // below this, waking the threads costs more than it saves

// Multiply-adds of the convolution (each of its three products has this many).
inline int64_t conv_macs(const ConvGeometry& g) { return g.batch * g.out_channels * g.out_size() * g.patch_size(); }

// Enough items to keep every thread busy (a multiple of the thread count, or many), and enough work.
inline bool spread_over_threads(int64_t items, const ConvGeometry& g) {
  const int threads = num_threads();
  return threads > 1 && conv_macs(g) >= kParallelMacs &&
         (items >= 4 * threads || (items >= threads && items % threads == 0));
}

// Runs body(chunk, item) for every item, in `chunks` contiguous chunks when spread.
template <class Body>
void for_items(int64_t items, bool spread, int64_t chunks, Body&& body) {
  parallel_chunks(items, spread ? chunks : 1, [&](int64_t chunk, int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) body(chunk, i);
  });
}

// The running thread's buffer number Slot of at least `size` values, reused across calls.
template <class T, int Slot = 0>
T* scratch(int64_t size) {
  thread_local std::vector<T> buffer;
  if (static_cast<int64_t>(buffer.size()) < size) buffer.resize(size);
  return buffer.data();
}

}  // namespace rag6d::conv_work
