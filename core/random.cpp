#include "core/random.h"

#include "core/strided.h"

namespace rag6d {

Generator& default_generator() {
  static Generator gen;
  return gen;
}

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

uint64_t derive_seed(uint64_t seed, std::initializer_list<uint64_t> ids) {
  uint64_t h = splitmix64(seed);
  for (uint64_t id : ids) h = splitmix64(h ^ id);
  return h;
}

namespace {
template <class Sample>
Tensor& fill_random(Tensor& t, Sample&& sample) {
  dispatch(t.dtype(), [&](auto zero) {
    using T = decltype(zero);
    T* p = static_cast<T*>(t.storage()->data);
    for_each_offset(t, [&](int64_t o) { p[o] = static_cast<T>(sample()); });
  });
  ++t.storage()->version;
  return t;
}
}  // namespace

Tensor& uniform_(Tensor& t, double lo, double hi, Generator& gen) {
  std::uniform_real_distribution<double> dist(lo, hi);
  return fill_random(t, [&] { return dist(gen.engine()); });
}

Tensor& normal_(Tensor& t, double mean, double stddev, Generator& gen) {
  std::normal_distribution<double> dist(mean, stddev);
  return fill_random(t, [&] { return dist(gen.engine()); });
}

Tensor rand(const Shape& shape, Generator& gen, DType dtype) {
  Tensor t = Tensor::empty(shape, dtype);
  return uniform_(t, 0.0, 1.0, gen);
}

Tensor randn(const Shape& shape, Generator& gen, DType dtype) {
  Tensor t = Tensor::empty(shape, dtype);
  return normal_(t, 0.0, 1.0, gen);
}

}  // namespace rag6d
