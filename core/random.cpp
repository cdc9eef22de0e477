#include "core/random.h"

#include "core/strided.h"

namespace rag6d {

Generator& default_generator() {
  static Generator gen;
  return gen;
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
