#pragma once
// Internal: a sum the compiler vectorises without -ffast-math. The terms are kept in kLanes
// interleaved partial sums, added in a fixed order at the end, so the result does not depend on
// the machine; one running sum would be a serial chain of dependent adds (and forbid reordering).
#include <cstdint>
#include <utility>

namespace rag6d {

// The sum of term(j) for j < n, accumulated in Acc.
template <class Acc, class F>
Acc lane_sum(int64_t n, F term) {
  constexpr int kLanes = 16;
  Acc lanes[kLanes] = {};
  int64_t j = 0;
  for (; j + kLanes <= n; j += kLanes)
    for (int k = 0; k < kLanes; ++k) lanes[k] += term(j + k);
  for (int k = 0; j < n; ++j, ++k) lanes[k] += term(j);
  Acc sum = 0;
  for (Acc lane : lanes) sum += lane;
  return sum;
}

// The sums of first(j) and of second(j) for j < n, in one pass.
template <class Acc, class F, class G>
std::pair<Acc, Acc> lane_sums(int64_t n, F first, G second) {
  constexpr int kLanes = 16;
  Acc a[kLanes] = {}, b[kLanes] = {};
  int64_t j = 0;
  for (; j + kLanes <= n; j += kLanes)
    for (int k = 0; k < kLanes; ++k) {
      a[k] += first(j + k);
      b[k] += second(j + k);
    }
  for (int k = 0; j < n; ++j, ++k) {
    a[k] += first(j);
    b[k] += second(j);
  }
  Acc sa = 0, sb = 0;
  for (int k = 0; k < kLanes; ++k) {
    sa += a[k];
    sb += b[k];
  }
  return {sa, sb};
}

}  // namespace rag6d
