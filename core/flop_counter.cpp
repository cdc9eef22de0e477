#include "core/flop_counter.h"

#include <atomic>

namespace rag6d {

namespace {
std::atomic<int> g_active{0};
std::atomic<int64_t> g_flops{0};
}  // namespace

FlopCounter::FlopCounter() : start_(g_flops.load()) { ++g_active; }
FlopCounter::~FlopCounter() { --g_active; }
int64_t FlopCounter::flops() const { return g_flops.load() - start_; }

namespace {
FlopProfile* g_profile = nullptr;
}

FlopProfile::FlopProfile() { g_profile = this; }
FlopProfile::~FlopProfile() { g_profile = nullptr; }

FlopScope::FlopScope(const char* name) : name_(name) {
  if (g_profile) {
    ++g_active;
    start_ = g_flops.load();
  }
}

FlopScope::~FlopScope() {
  if (start_ < 0) return;
  --g_active;
  const int64_t flops = g_flops.load() - start_;
  if (!g_profile) return;
  for (auto& [block, total] : g_profile->blocks)
    if (block == name_) {
      total += flops;
      return;
    }
  g_profile->blocks.emplace_back(name_, flops);
}

void count_flops(int64_t flops) {
  if (g_active.load(std::memory_order_relaxed) > 0) g_flops.fetch_add(flops, std::memory_order_relaxed);
}

}  // namespace rag6d
