#include "core/tensor.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "core/autograd.h"
#include "core/buffer_cache.h"
#include "core/parallel.h"
#include "core/strided.h"

namespace rag6d {

const char* dtype_name(DType dtype) { return dtype == DType::F32 ? "float32" : "float64"; }
size_t dtype_size(DType dtype) { return dtype == DType::F32 ? 4 : 8; }

std::string shape_str(const Shape& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

int64_t shape_numel(const Shape& shape) {
  int64_t n = 1;
  for (int64_t s : shape) n *= s;
  return n;
}

int64_t wrap_dim(int64_t dim, int64_t rank, const char* op) {
  const int64_t wrapped = dim < 0 ? dim + rank : dim;
  if (wrapped < 0 || wrapped >= rank)
    throw std::invalid_argument(std::string(op) + ": dimension " + std::to_string(dim) +
                                " is out of range for a tensor of rank " + std::to_string(rank));
  return wrapped;
}

Storage::Storage(size_t n) : data(allocate_buffer(n)), bytes(n) {}
Storage::Storage(void* external, size_t n, std::shared_ptr<const void> keep_alive)
    : data(external), bytes(n), owner(std::move(keep_alive)) {}
Storage::~Storage() {
  if (!owner) release_buffer(data, bytes);
}

Shape contiguous_strides(const Shape& shape) {
  Shape strides(shape.size());
  int64_t s = 1;
  for (size_t i = shape.size(); i-- > 0;) {
    strides[i] = s;
    s *= shape[i];
  }
  return strides;
}

namespace {
void require_defined(const TensorImpl* impl) {
  if (!impl) throw std::logic_error("operation on an undefined tensor");
}
}  // namespace

Tensor Tensor::empty(const Shape& shape, DType dtype) {
  for (int64_t s : shape)
    if (s < 0) throw std::invalid_argument("empty: negative size in shape " + shape_str(shape));
  auto storage = std::make_shared<Storage>(shape_numel(shape) * dtype_size(dtype));
  return from_storage(std::move(storage), shape, contiguous_strides(shape), 0, dtype);
}

Tensor Tensor::from_storage(std::shared_ptr<Storage> storage, Shape shape, Shape strides, int64_t offset, DType dtype) {
  auto impl = std::make_shared<TensorImpl>();
  impl->storage = std::move(storage);
  impl->shape = std::move(shape);
  impl->strides = std::move(strides);
  impl->offset = offset;
  impl->dtype = dtype;
  return Tensor(std::move(impl));
}

const Shape& Tensor::shape() const {
  require_defined(impl_.get());
  return impl_->shape;
}
const Shape& Tensor::strides() const {
  require_defined(impl_.get());
  return impl_->strides;
}
int64_t Tensor::offset() const {
  require_defined(impl_.get());
  return impl_->offset;
}
DType Tensor::dtype() const {
  require_defined(impl_.get());
  return impl_->dtype;
}
const std::shared_ptr<Storage>& Tensor::storage() const {
  require_defined(impl_.get());
  return impl_->storage;
}
int64_t Tensor::size(int64_t d) const { return shape()[wrap_dim(d, dim(), "size")]; }

bool Tensor::is_contiguous() const {
  int64_t expected = 1;
  for (size_t i = shape().size(); i-- > 0;) {
    if (impl_->shape[i] != 1 && impl_->strides[i] != expected) return false;
    expected *= impl_->shape[i];
  }
  return true;
}

template <class T>
T* Tensor::data() const {
  constexpr DType want = sizeof(T) == 4 ? DType::F32 : DType::F64;
  if (dtype() != want)
    throw std::invalid_argument(std::string("data<") + dtype_name(want) + ">: tensor is " + dtype_name(dtype()));
  return static_cast<T*>(impl_->storage->data) + impl_->offset;
}
template float* Tensor::data<float>() const;
template double* Tensor::data<double>() const;

// ---- autograd accessors

bool Tensor::requires_grad() const { return impl_ && impl_->requires_grad; }

Tensor& Tensor::requires_grad_(bool value) {
  require_defined(impl_.get());
  if (impl_->grad_fn && !value) throw std::logic_error("requires_grad_(false) on a non-leaf tensor: use detach()");
  impl_->requires_grad = value;
  return *this;
}

Tensor Tensor::grad() const {
  require_defined(impl_.get());
  return impl_->grad ? Tensor(impl_->grad) : Tensor();
}

void Tensor::set_grad(const Tensor& g) {
  require_defined(impl_.get());
  impl_->grad = g.impl_ptr();
}

void Tensor::zero_grad() {
  require_defined(impl_.get());
  impl_->grad.reset();
}

void Tensor::backward(const Tensor& gradient, bool retain_graph) const { run_backward(*this, gradient, retain_graph); }

Tensor Tensor::detach() const {
  const Tensor& self = *this;
  return from_storage(self.storage(), self.shape(), self.strides(), self.offset(), self.dtype());
}

const std::shared_ptr<Node>& Tensor::grad_fn() const {
  require_defined(impl_.get());
  return impl_->grad_fn;
}

// ---- copies

Tensor Tensor::contiguous() const {
  if (is_contiguous()) return *this;
  return clone();
}

Tensor Tensor::clone() const {
  Tensor out = empty(shape(), dtype());
  {
    NoGradGuard no_grad;
    out.copy_(*this);
  }
  return record("clone", out, {*this}, [](const Tensor& g) { return std::vector<Tensor>{g}; });
}

Tensor Tensor::to(DType target) const {
  if (target == dtype()) return *this;
  Tensor out = empty(shape(), target);
  {
    NoGradGuard no_grad;
    out.copy_(*this);
  }
  const DType source = dtype();
  return record("to", out, {*this}, [source](const Tensor& g) { return std::vector<Tensor>{g.to(source)}; });
}

Tensor& Tensor::fill_(double value) {
  dispatch(dtype(), [&](auto zero) {
    using T = decltype(zero);
    for_each_offset(*this, [&](int64_t o) { static_cast<T*>(impl_->storage->data)[o] = static_cast<T>(value); });
  });
  ++impl_->storage->version;
  return *this;
}

Tensor& Tensor::copy_(const Tensor& src) {
  const Tensor s = src.expand(shape());
  const int64_t n = numel();
  const bool dense = is_contiguous() && s.is_contiguous();
  // One value everywhere (the gradient of a sum, expanded): a fill.
  const bool broadcast = std::all_of(s.strides().begin(), s.strides().end(), [](int64_t st) { return st == 0; });
  dispatch(dtype(), [&](auto zero_dst) {
    using D = decltype(zero_dst);
    dispatch(s.dtype(), [&](auto zero_src) {
      using S = decltype(zero_src);
      D* dst = static_cast<D*>(impl_->storage->data);
      const S* from = static_cast<const S*>(s.storage()->data);
      if (dense || (broadcast && is_contiguous())) {  // flat loops, on the threads when large
        D* out = dst + offset();
        const S* in = from + s.offset();
        parallel_for(n, 1, [&](int64_t begin, int64_t end) {
          if (broadcast)
            std::fill(out + begin, out + end, static_cast<D>(*in));
          else
            for (int64_t i = begin; i < end; ++i) out[i] = static_cast<D>(in[i]);
        });
        return;
      }
      for_each_offset2(*this, s, [&](int64_t o, int64_t so) { dst[o] = static_cast<D>(from[so]); });
    });
  });
  ++impl_->storage->version;
  return *this;
}

// ---- element access

namespace {
int64_t element_offset(const Tensor& t, std::initializer_list<int64_t> index) {
  if (static_cast<int64_t>(index.size()) != t.dim())
    throw std::invalid_argument("at: " + std::to_string(index.size()) + " indices for a tensor of shape " +
                                shape_str(t.shape()));
  int64_t o = t.offset(), d = 0;
  for (int64_t i : index) {
    if (i < 0 || i >= t.shape()[d])
      throw std::out_of_range("at: index " + std::to_string(i) + " out of range in dimension " + std::to_string(d) +
                              " of shape " + shape_str(t.shape()));
    o += i * t.strides()[d++];
  }
  return o;
}
}  // namespace

double Tensor::item() const {
  if (numel() != 1) throw std::invalid_argument("item: tensor of shape " + shape_str(shape()) + " is not one value");
  return to_doubles()[0];
}

double Tensor::at(std::initializer_list<int64_t> index) const {
  const int64_t o = element_offset(*this, index);
  return dtype() == DType::F32 ? static_cast<const float*>(storage()->data)[o]
                               : static_cast<const double*>(storage()->data)[o];
}

void Tensor::set(std::initializer_list<int64_t> index, double value) {
  const int64_t o = element_offset(*this, index);
  if (dtype() == DType::F32)
    static_cast<float*>(storage()->data)[o] = static_cast<float>(value);
  else
    static_cast<double*>(storage()->data)[o] = value;
  ++storage()->version;
}

std::vector<double> Tensor::to_doubles() const {
  std::vector<double> out;
  out.reserve(numel());
  dispatch(dtype(), [&](auto zero) {
    using T = decltype(zero);
    const T* p = static_cast<const T*>(storage()->data);
    for_each_offset(*this, [&](int64_t o) { out.push_back(p[o]); });
  });
  return out;
}

std::vector<float> Tensor::to_floats() const {
  const std::vector<double> d = to_doubles();
  return std::vector<float>(d.begin(), d.end());
}

std::string Tensor::str(int max_per_dim) const {
  if (!defined()) return "Tensor(undefined)";
  std::ostringstream out;
  out << "Tensor(shape=" << shape_str(shape()) << ", dtype=" << dtype_name(dtype()) << ") ";
  const std::vector<double> values = to_doubles();
  const Shape& sh = shape();
  // Recursive printer that elides the middle of long dimensions.
  std::function<void(size_t, int64_t)> print = [&](size_t d, int64_t base) {
    if (d == sh.size()) {
      out << std::setprecision(6) << values[base];
      return;
    }
    int64_t stride = 1;
    for (size_t i = d + 1; i < sh.size(); ++i) stride *= sh[i];
    out << "[";
    for (int64_t i = 0; i < sh[d]; ++i) {
      if (sh[d] > 2 * max_per_dim && i == max_per_dim) {
        out << "..., ";
        i = sh[d] - max_per_dim;
      }
      print(d + 1, base + i * stride);
      if (i + 1 < sh[d]) out << ", ";
    }
    out << "]";
  };
  print(0, 0);
  return out.str();
}

std::ostream& operator<<(std::ostream& os, const Tensor& t) { return os << t.str(); }

// ---- factories

Tensor full(const Shape& shape, double value, DType dtype) {
  Tensor t = Tensor::empty(shape, dtype);
  t.fill_(value);
  return t;
}
Tensor zeros(const Shape& shape, DType dtype) { return full(shape, 0.0, dtype); }
Tensor ones(const Shape& shape, DType dtype) { return full(shape, 1.0, dtype); }
Tensor scalar_tensor(double value, DType dtype) { return full({}, value, dtype); }

Tensor from_vector(const std::vector<double>& values, const Shape& shape, DType dtype) {
  if (static_cast<int64_t>(values.size()) != shape_numel(shape))
    throw std::invalid_argument("from_vector: " + std::to_string(values.size()) + " values for shape " +
                                shape_str(shape));
  Tensor t = Tensor::empty(shape, dtype);
  dispatch(dtype, [&](auto zero) {
    using T = decltype(zero);
    T* p = t.data<T>();
    for (size_t i = 0; i < values.size(); ++i) p[i] = static_cast<T>(values[i]);
  });
  return t;
}

Tensor from_vector(const std::vector<float>& values, const Shape& shape) {
  return from_vector(std::vector<double>(values.begin(), values.end()), shape, DType::F32);
}

Tensor arange(int64_t n, DType dtype) {
  std::vector<double> v(n);
  for (int64_t i = 0; i < n; ++i) v[i] = static_cast<double>(i);
  return from_vector(v, {n}, dtype);
}

}  // namespace rag6d
