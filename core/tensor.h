#pragma once
// Tensor: shared storage + shape + strides + offset (as ggml / PyTorch). Views (reshape, permute,
// slice, expand, ...) share storage; contiguous() copies only when the layout needs it. Every
// operation on tensors that require grad records an autograd node (core/autograd.h).
#include <cstdint>
#include <initializer_list>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace rag6d {

enum class DType : uint8_t { F32, F64 };
const char* dtype_name(DType dtype);
size_t dtype_size(DType dtype);

using Shape = std::vector<int64_t>;
std::string shape_str(const Shape& shape);
int64_t shape_numel(const Shape& shape);
Shape contiguous_strides(const Shape& shape);  // row-major strides, in elements

// A flat, 64-byte aligned buffer. The version counter is bumped by every in-place write, so that
// autograd can tell when a tensor saved for backward was modified after being saved.
struct Storage {
  explicit Storage(size_t bytes);
  // Memory owned by someone else (a numpy array of the Python module), kept alive by `owner` for as
  // long as the storage lives.
  Storage(void* data, size_t bytes, std::shared_ptr<const void> owner);
  ~Storage();
  Storage(const Storage&) = delete;
  Storage& operator=(const Storage&) = delete;

  void* data = nullptr;
  size_t bytes = 0;
  uint64_t version = 0;
  std::shared_ptr<const void> owner;  // null when the storage allocated `data` itself
};

struct Node;
class Tensor;

struct TensorImpl {
  std::shared_ptr<Storage> storage;
  Shape shape, strides;  // strides in elements
  int64_t offset = 0;    // in elements
  DType dtype = DType::F32;
  bool requires_grad = false;
  std::shared_ptr<TensorImpl> grad;  // accumulated gradient of a leaf
  std::shared_ptr<Node> grad_fn;     // the node that produced this tensor (null for leaves)
};

class Tensor {
 public:
  Tensor() = default;
  explicit Tensor(std::shared_ptr<TensorImpl> impl) : impl_(std::move(impl)) {}

  // A new contiguous tensor with uninitialised values.
  static Tensor empty(const Shape& shape, DType dtype = DType::F32);
  // A tensor over existing storage (views use this).
  static Tensor from_storage(std::shared_ptr<Storage> storage, Shape shape, Shape strides, int64_t offset, DType dtype);

  bool defined() const { return impl_ != nullptr; }
  const Shape& shape() const;
  const Shape& strides() const;
  int64_t offset() const;
  int64_t dim() const { return static_cast<int64_t>(shape().size()); }
  int64_t size(int64_t d) const;  // negative d counts from the end
  int64_t numel() const { return shape_numel(shape()); }
  DType dtype() const;
  bool is_contiguous() const;

  // Pointer to the first element (offset applied); T must match the dtype.
  template <class T>
  T* data() const;
  const std::shared_ptr<Storage>& storage() const;
  TensorImpl* impl() const { return impl_.get(); }
  const std::shared_ptr<TensorImpl>& impl_ptr() const { return impl_; }

  // ---- autograd
  bool requires_grad() const;
  // Marks a leaf as requiring grad (a parameter or an input of a gradient check).
  Tensor& requires_grad_(bool value = true);
  Tensor grad() const;  // undefined until backward reaches this leaf
  void set_grad(const Tensor& g);
  void zero_grad();
  // Back-propagates from this tensor; a scalar needs no gradient argument.
  void backward(const Tensor& gradient = Tensor(), bool retain_graph = false) const;
  // The same data, cut from the graph.
  Tensor detach() const;
  const std::shared_ptr<Node>& grad_fn() const;

  // ---- views (share storage; differentiable)
  Tensor reshape(const Shape& shape) const;  // -1 infers one size; copies only when not viewable
  Tensor view(const Shape& shape) const;     // like reshape, but never copies (throws instead)
  Tensor permute(const std::vector<int64_t>& dims) const;
  Tensor transpose(int64_t a, int64_t b) const;
  Tensor slice(int64_t dim, int64_t start, int64_t end, int64_t step = 1) const;
  Tensor narrow(int64_t dim, int64_t start, int64_t length) const { return slice(dim, start, start + length); }
  Tensor select(int64_t dim, int64_t index) const;  // removes the dimension
  Tensor expand(const Shape& shape) const;          // -1 keeps a size; new leading dims allowed
  Tensor squeeze(int64_t dim) const;
  Tensor unsqueeze(int64_t dim) const;
  Tensor flatten(int64_t start = 0, int64_t end = -1) const;

  // ---- copies
  Tensor contiguous() const;  // this tensor when already contiguous
  Tensor clone() const;       // always a new contiguous copy (differentiable)
  Tensor to(DType dtype) const;

  // ---- in-place writes (bump the storage version; not differentiable)
  Tensor& fill_(double value);
  Tensor& copy_(const Tensor& src);  // src broadcast to this shape

  // ---- element access, for tests and small glue code
  double item() const;  // the single element
  double at(std::initializer_list<int64_t> index) const;
  void set(std::initializer_list<int64_t> index, double value);
  std::vector<float> to_floats() const;
  std::vector<double> to_doubles() const;
  std::string str(int max_per_dim = 6) const;

 private:
  std::shared_ptr<TensorImpl> impl_;
};

std::ostream& operator<<(std::ostream& os, const Tensor& t);

// ---- factories
Tensor zeros(const Shape& shape, DType dtype = DType::F32);
Tensor ones(const Shape& shape, DType dtype = DType::F32);
Tensor full(const Shape& shape, double value, DType dtype = DType::F32);
Tensor from_vector(const std::vector<float>& values, const Shape& shape);
Tensor from_vector(const std::vector<double>& values, const Shape& shape, DType dtype);
Tensor scalar_tensor(double value, DType dtype = DType::F32);
Tensor arange(int64_t n, DType dtype = DType::F32);

// Normalises a possibly negative dimension index against rank; throws naming `op` when out of range.
int64_t wrap_dim(int64_t dim, int64_t rank, const char* op);

}  // namespace rag6d
