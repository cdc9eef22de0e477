#include "core/buffer_cache.h"

#include <sys/mman.h>
#include <unistd.h>

#include <cstdlib>
#include <map>
#include <mutex>
#include <new>
#include <vector>

namespace rag6d {

namespace {

constexpr size_t kMinCached = size_t(256) << 10;  // below: malloc reuses its own free chunks
constexpr size_t kHugeAlign = size_t(2) << 20;
constexpr size_t kMinHuge = size_t(4) << 20;

// The size class of a cached buffer: `bytes` rounded up to a quarter of its power of two.
size_t size_class(size_t bytes) {
  const int top = 63 - __builtin_clzll(bytes);
  const size_t step = size_t(1) << (top - 2);
  return (bytes + step - 1) / step * step;
}

void* system_allocate(size_t bytes) {
  const size_t align = bytes >= kMinHuge ? kHugeAlign : 64;
  void* p = std::aligned_alloc(align, (bytes + align - 1) / align * align);
  if (!p) throw std::bad_alloc();
  if (bytes >= kMinHuge) madvise(p, bytes, MADV_HUGEPAGE);  // a hint: failure only costs speed
  return p;
}

class Cache {
 public:
  // A cached buffer of class cls or, failing that, of the next classes up to 1.5 cls: sizes that
  // vary a little from step to step (positive pixels per image) still find one, without the page
  // faults of fresh memory. It returns to the cache under the class of its new size, which is
  // smaller than its own: wasted slack, never too small a buffer.
  void* take(size_t cls) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = free_.lower_bound(cls); it != free_.end() && 2 * it->first <= 3 * cls; ++it) {
      if (it->second.empty()) continue;
      void* p = it->second.back();
      it->second.pop_back();
      cached_ -= it->first;
      return p;
    }
    return nullptr;
  }

  // Keeps p for reuse unless the cache is full; returns false when the caller must free it.
  bool put(void* p, size_t cls) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (cached_ + cls > capacity_) return false;
    free_[cls].push_back(p);
    cached_ += cls;
    return true;
  }

  size_t trim() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [cls, list] : free_)
      for (void* p : list) std::free(p);
    free_.clear();
    const size_t freed = cached_;
    cached_ = 0;
    return freed;
  }

 private:
  std::mutex mutex_;
  std::map<size_t, std::vector<void*>> free_;
  size_t cached_ = 0;
  const size_t capacity_ = size_t(sysconf(_SC_PHYS_PAGES)) * size_t(sysconf(_SC_PAGESIZE)) / 8;
};

Cache& cache() {
  static Cache* c = new Cache;  // never destroyed: tensors may be released during static destruction
  return *c;
}

}  // namespace

void* allocate_buffer(size_t bytes) {
  if (bytes == 0) return nullptr;
  if (bytes < kMinCached) return system_allocate(bytes);
  const size_t cls = size_class(bytes);
  if (void* p = cache().take(cls)) return p;
  return system_allocate(cls);
}

void release_buffer(void* p, size_t bytes) {
  if (!p) return;
  if (bytes < kMinCached || !cache().put(p, size_class(bytes))) std::free(p);
}

size_t trim_buffer_cache() { return cache().trim(); }

}  // namespace rag6d
