// The kernels' thread pool (core/parallel.h): every item exactly once, fixed chunk boundaries,
// nested calls, exceptions, and a thread-count change.
#include <atomic>
#include <catch2/catch.hpp>
#include <stdexcept>
#include <vector>

#include "core/parallel.h"

using namespace rag6d;

TEST_CASE("parallel_chunks runs every item once, in chunks fixed by n and the chunk count") {
  const int saved = num_threads();
  set_num_threads(2);
  const int64_t n = 1000, chunks = 7;
  std::vector<int> hits(n, 0);
  std::vector<std::pair<int64_t, int64_t>> ranges(chunks);
  parallel_chunks(n, chunks, [&](int64_t c, int64_t begin, int64_t end) {
    ranges[c] = {begin, end};
    for (int64_t i = begin; i < end; ++i) ++hits[i];
  });
  for (int h : hits) REQUIRE(h == 1);
  for (int64_t c = 0; c < chunks; ++c) CHECK(ranges[c] == std::make_pair(n * c / chunks, n * (c + 1) / chunks));
  set_num_threads(saved);
}

TEST_CASE("parallel_for nests serially and sums independent of the thread count") {
  const int saved = num_threads();
  auto total = [] {
    std::atomic<int64_t> sum{0};
    parallel_for(64, kMinParallelWork, [&](int64_t begin, int64_t end) {
      for (int64_t i = begin; i < end; ++i)
        parallel_for(100, kMinParallelWork, [&](int64_t b, int64_t e) {  // nested: runs in this chunk
          for (int64_t j = b; j < e; ++j) sum += i * j;
        });
    });
    return sum.load();
  };
  set_num_threads(1);
  const int64_t one = total();
  set_num_threads(3);
  CHECK(total() == one);
  CHECK(one == (63 * 64 / 2) * (99 * 100 / 2));
  set_num_threads(saved);
}

TEST_CASE("an exception in a parallel chunk reaches the caller") {
  const int saved = num_threads();
  set_num_threads(2);
  CHECK_THROWS_AS(parallel_chunks(8, 8,
                                  [](int64_t c, int64_t, int64_t) {
                                    if (c == 5) throw std::runtime_error("chunk 5");
                                  }),
                  std::runtime_error);
  std::atomic<int64_t> items{0};  // the pool still works afterwards
  parallel_chunks(100, 4, [&](int64_t, int64_t b, int64_t e) { items += e - b; });
  CHECK(items.load() == 100);
  set_num_threads(saved);
}
