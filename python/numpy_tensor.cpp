#include "python/numpy_tensor.h"

namespace rag6d::python {

namespace {

// Whether the tensor can share the array's memory: float32, and every stride a non-negative
// whole number of elements.
bool shareable(const py::array& a) {
  if (!a.dtype().is(py::dtype::of<float>())) return false;
  for (py::ssize_t d = 0; d < a.ndim(); ++d)
    if (a.strides(d) < 0 || a.strides(d) % static_cast<py::ssize_t>(sizeof(float))) return false;
  return reinterpret_cast<uintptr_t>(a.data()) % alignof(float) == 0;
}

}  // namespace

Tensor tensor_from_numpy(const py::array& given) {
  const py::array a = shareable(given) ? given : py::array_t<float, py::array::c_style | py::array::forcecast>(given);
  Shape shape, strides;
  int64_t extent = 1;  // elements from the first to one past the last
  for (py::ssize_t d = 0; d < a.ndim(); ++d) {
    shape.push_back(a.shape(d));
    strides.push_back(a.strides(d) / static_cast<py::ssize_t>(sizeof(float)));
    if (a.shape(d) == 0) extent = 0;
  }
  for (size_t d = 0; extent && d < shape.size(); ++d) extent += (shape[d] - 1) * strides[d];
  // The array is released with the GIL held, whichever thread drops the last reference.
  std::shared_ptr<const void> owner(new py::object(a), [](const py::object* o) {
    py::gil_scoped_acquire gil;
    delete o;
  });
  auto storage = std::make_shared<Storage>(const_cast<void*>(a.data()), extent * sizeof(float), std::move(owner));
  return Tensor::from_storage(std::move(storage), shape, strides, 0, DType::F32);
}

py::array numpy_from_tensor(const Tensor& t) {
  const size_t item = dtype_size(t.dtype());
  std::vector<py::ssize_t> shape, strides;
  for (int64_t d = 0; d < t.dim(); ++d) {
    shape.push_back(t.size(d));
    strides.push_back(t.strides()[d] * static_cast<py::ssize_t>(item));
  }
  const py::capsule owner(new std::shared_ptr<Storage>(t.storage()),
                          [](void* p) { delete static_cast<std::shared_ptr<Storage>*>(p); });
  const char* data = static_cast<const char*>(t.storage()->data) + t.offset() * item;
  const py::dtype dtype = t.dtype() == DType::F64 ? py::dtype::of<double>() : py::dtype::of<float>();
  return py::array(dtype, shape, strides, data, owner);
}

}  // namespace rag6d::python
