#pragma once
// Internal: a sum the compiler vectorises without -ffast-math. The terms are kept in kLanes
// interleaved partial sums, added in a fixed order at the end, so the result does not depend on
// the machine; one running sum would be a serial chain of dependent adds (and forbid reordering).
#include <cstdint>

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

}  // namespace rag6d
