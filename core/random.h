#pragma once
// Seeded random numbers for initialisation, sampling and tests. Every random function takes a
// Generator; default_generator() is the process-wide one (seed it for reproducible runs).
#include <cstdint>
#include <initializer_list>
#include <random>

#include "core/tensor.h"

namespace rag6d {

class Generator {
 public:
  explicit Generator(uint64_t seed = 0x5eed) : engine_(seed) {}
  void seed(uint64_t s) { engine_.seed(s); }
  std::mt19937_64& engine() { return engine_; }
  double uniform(double lo = 0, double hi = 1) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
  double normal(double mean = 0, double stddev = 1) { return std::normal_distribution<double>(mean, stddev)(engine_); }
  int64_t randint(int64_t lo, int64_t hi) { return std::uniform_int_distribution<int64_t>(lo, hi - 1)(engine_); }

 private:
  std::mt19937_64 engine_;
};

Generator& default_generator();

// A seed derived from a base seed and a sequence of ids (a splitmix64 chain): independent streams for
// (seed, epoch, item) or (seed, scene, image) without any state shared between threads.
uint64_t splitmix64(uint64_t x);
uint64_t derive_seed(uint64_t seed, std::initializer_list<uint64_t> ids);

Tensor rand(const Shape& shape, Generator& gen, DType dtype = DType::F32);   // U[0, 1)
Tensor randn(const Shape& shape, Generator& gen, DType dtype = DType::F32);  // N(0, 1)
Tensor& uniform_(Tensor& t, double lo, double hi, Generator& gen);
Tensor& normal_(Tensor& t, double mean, double stddev, Generator& gen);

}  // namespace rag6d
