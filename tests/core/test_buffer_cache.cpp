// The tensor allocator's cache (core/buffer_cache.h): released large buffers come back for requests
// of their size class or somewhat smaller, never for larger ones, and every buffer is aligned.
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>

#include "core/buffer_cache.h"

using namespace rag6d;

namespace {
constexpr size_t kMB = size_t(1) << 20;
bool aligned(void* p, size_t to) { return reinterpret_cast<uintptr_t>(p) % to == 0; }
}  // namespace

TEST_CASE("buffer cache reuses a released buffer for its class and for requests down to 2/3 of it") {
  trim_buffer_cache();
  void* a = allocate_buffer(1400 * 1024);  // class 1.5 MB
  REQUIRE(aligned(a, 64));
  std::memset(a, 1, 1400 * 1024);
  release_buffer(a, 1400 * 1024);
  void* same_class = allocate_buffer(1300 * 1024);
  CHECK(same_class == a);
  release_buffer(same_class, 1300 * 1024);
  void* smaller = allocate_buffer(kMB);  // class 1 MB: 1.5 MB is within 1.5x
  CHECK(smaller == a);
  std::memset(smaller, 2, kMB);
  release_buffer(smaller, kMB);                      // now filed under 1 MB
  void* much_smaller = allocate_buffer(600 * 1024);  // class 640 KB: 1 MB is more than 1.5x
  CHECK(much_smaller != a);
  void* larger = allocate_buffer(2 * kMB);  // never a buffer that is too small
  CHECK(larger != a);
  CHECK(allocate_buffer(kMB) == a);
  release_buffer(a, kMB);
  release_buffer(much_smaller, 600 * 1024);
  release_buffer(larger, 2 * kMB);
  CHECK(trim_buffer_cache() > 0);
}

TEST_CASE("buffer cache: large buffers are 2 MB aligned, small ones bypass the cache, zero bytes is null") {
  trim_buffer_cache();
  void* big = allocate_buffer(5 * kMB);
  CHECK(aligned(big, 2 * kMB));
  std::memset(big, 0, 5 * kMB);
  release_buffer(big, 5 * kMB);
  void* small = allocate_buffer(1000);
  CHECK(aligned(small, 64));
  release_buffer(small, 1000);
  CHECK(trim_buffer_cache() == size_t(5) * kMB);  // only the big one was cached (5 MB is a class)
  CHECK(allocate_buffer(0) == nullptr);
  release_buffer(nullptr, 0);
}
