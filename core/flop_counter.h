#pragma once
// Counts the floating-point operations of every GEMM (2 M N K each; convolutions, attention and
// linear layers all go through core/gemm) while a FlopCounter is alive, for `rag6d model-info`.
// Elementwise work is not counted: it is a small share of these networks' FLOPs.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace rag6d {

class FlopCounter {
 public:
  FlopCounter();
  ~FlopCounter();
  FlopCounter(const FlopCounter&) = delete;
  FlopCounter& operator=(const FlopCounter&) = delete;
  int64_t flops() const;  // counted since construction

 private:
  int64_t start_;
};

// Called by gemm; a no-op unless a FlopCounter is alive.
void count_flops(int64_t flops);

// FLOPs per named block of a forward pass: while a FlopProfile is alive, every FlopScope adds
// the FLOPs counted during its lifetime to the profile under its name (blocks must not nest).
struct FlopProfile {
  FlopProfile();
  ~FlopProfile();
  FlopProfile(const FlopProfile&) = delete;
  FlopProfile& operator=(const FlopProfile&) = delete;
  std::vector<std::pair<std::string, int64_t>> blocks;  // in first-seen order
};

class FlopScope {
 public:
  explicit FlopScope(const char* name);
  ~FlopScope();
  FlopScope(const FlopScope&) = delete;
  FlopScope& operator=(const FlopScope&) = delete;

 private:
  const char* name_;
  int64_t start_ = -1;  // -1: no profile was active
};

}  // namespace rag6d
