#include "core/log.h"

#include <atomic>
#include <cstdio>
#include <mutex>
#include <set>

namespace rag6d {

namespace {
std::atomic<Verbosity> g_verbosity{Verbosity::lines};
}  // namespace

void set_verbosity(Verbosity verbosity) { g_verbosity = verbosity; }
Verbosity verbosity() { return g_verbosity; }
bool quiet() { return verbosity() == Verbosity::quiet; }

void warn_once(const std::string& message) {
  static std::mutex mutex;
  static std::set<std::string> printed;
  std::lock_guard<std::mutex> lock(mutex);
  if (message.empty() || quiet() || !printed.insert(message).second) return;
  std::fprintf(stderr, "warning: %s\n", message.c_str());
}

}  // namespace rag6d
