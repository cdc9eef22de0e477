// Views: new shape/strides/offset over the same storage, each differentiable.
#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "core/autograd.h"
#include "core/ops.h"

namespace rag6d {

namespace {

Tensor make_view(const Tensor& t, Shape shape, Shape strides, int64_t offset) {
  return Tensor::from_storage(t.storage(), std::move(shape), std::move(strides), offset, t.dtype());
}

Shape infer_shape(const Shape& requested, int64_t numel, const char* op, const Shape& from) {
  Shape shape = requested;
  int64_t known = 1, infer = -1;
  for (size_t i = 0; i < shape.size(); ++i) {
    if (shape[i] == -1) {
      if (infer >= 0) throw std::invalid_argument(std::string(op) + ": more than one -1 in " + shape_str(requested));
      infer = static_cast<int64_t>(i);
    } else if (shape[i] < 0) {
      throw std::invalid_argument(std::string(op) + ": invalid size in " + shape_str(requested));
    } else {
      known *= shape[i];
    }
  }
  if (infer >= 0 && known > 0 && numel % known == 0) shape[infer] = numel / known;
  if (shape_numel(shape) != numel)
    throw std::invalid_argument(std::string(op) + ": cannot reshape " + shape_str(from) + " (" + std::to_string(numel) +
                                " elements) to " + shape_str(requested));
  return shape;
}

}  // namespace

Tensor Tensor::view(const Shape& requested) const {
  const Shape new_shape = infer_shape(requested, numel(), "view", shape());
  if (!is_contiguous())
    throw std::invalid_argument("view: tensor of shape " + shape_str(shape()) +
                                " is not contiguous; use reshape() (which copies) instead");
  const Shape old_shape = shape();
  Tensor out = make_view(*this, new_shape, contiguous_strides(new_shape), offset());
  return record("view", out, {*this},
                [old_shape](const Tensor& g) { return std::vector<Tensor>{g.reshape(old_shape)}; });
}

Tensor Tensor::reshape(const Shape& requested) const {
  if (is_contiguous()) return view(requested);
  return contiguous().view(requested);
}

Tensor Tensor::permute(const std::vector<int64_t>& dims) const {
  const int64_t rank = dim();
  if (static_cast<int64_t>(dims.size()) != rank)
    throw std::invalid_argument("permute: " + std::to_string(dims.size()) + " dims for a tensor of shape " +
                                shape_str(shape()));
  Shape new_shape(rank), new_strides(rank);
  std::vector<int64_t> inverse(rank, -1);
  for (int64_t i = 0; i < rank; ++i) {
    const int64_t d = wrap_dim(dims[i], rank, "permute");
    if (inverse[d] >= 0) throw std::invalid_argument("permute: dimension " + std::to_string(d) + " repeated");
    inverse[d] = i;
    new_shape[i] = shape()[d];
    new_strides[i] = strides()[d];
  }
  Tensor out = make_view(*this, new_shape, new_strides, offset());
  return record("permute", out, {*this},
                [inverse](const Tensor& g) { return std::vector<Tensor>{g.permute(inverse)}; });
}

Tensor Tensor::transpose(int64_t a, int64_t b) const {
  std::vector<int64_t> dims(dim());
  std::iota(dims.begin(), dims.end(), 0);
  std::swap(dims[wrap_dim(a, dim(), "transpose")], dims[wrap_dim(b, dim(), "transpose")]);
  return permute(dims);
}

Tensor Tensor::slice(int64_t d, int64_t start, int64_t end, int64_t step) const {
  d = wrap_dim(d, dim(), "slice");
  const int64_t n = shape()[d];
  if (step < 1) throw std::invalid_argument("slice: step must be positive, got " + std::to_string(step));
  if (start < 0) start += n;
  if (end < 0) end += n;
  start = std::clamp<int64_t>(start, 0, n);
  end = std::clamp<int64_t>(end, start, n);
  Shape new_shape = shape(), new_strides = strides();
  new_shape[d] = (end - start + step - 1) / step;
  new_strides[d] *= step;
  Tensor out = make_view(*this, new_shape, new_strides, offset() + start * strides()[d]);
  const Shape in_shape = shape();
  const DType type = dtype();
  return record("slice", out, {*this}, [=](const Tensor& g) {
    Tensor full_grad = zeros(in_shape, type);
    full_grad.slice(d, start, end, step).copy_(g);
    return std::vector<Tensor>{full_grad};
  });
}

Tensor Tensor::select(int64_t d, int64_t index) const {
  d = wrap_dim(d, dim(), "select");
  if (index < 0) index += shape()[d];
  if (index < 0 || index >= shape()[d])
    throw std::out_of_range("select: index " + std::to_string(index) + " out of range for dimension " +
                            std::to_string(d) + " of shape " + shape_str(shape()));
  return slice(d, index, index + 1).squeeze(d);
}

Tensor Tensor::expand(const Shape& requested) const {
  const int64_t rank = static_cast<int64_t>(requested.size());
  const int64_t lead = rank - dim();
  if (lead < 0)
    throw std::invalid_argument("expand: cannot expand " + shape_str(shape()) + " to fewer dimensions " +
                                shape_str(requested));
  Shape new_shape(rank), new_strides(rank);
  for (int64_t i = 0; i < rank; ++i) {
    const int64_t src = i - lead;
    const int64_t have = src >= 0 ? shape()[src] : 1;
    const int64_t want = requested[i] == -1 ? have : requested[i];
    if (src < 0 && requested[i] == -1) throw std::invalid_argument("expand: -1 in a new leading dimension");
    if (have != want && have != 1)
      throw std::invalid_argument("expand: cannot expand " + shape_str(shape()) + " to " + shape_str(requested));
    new_shape[i] = want;
    new_strides[i] = (src >= 0 && have == want) ? strides()[src] : 0;
  }
  if (new_shape == shape()) return *this;
  Tensor out = make_view(*this, new_shape, new_strides, offset());
  // The engine sums the gradient back to this tensor's shape.
  return record("expand", out, {*this}, [](const Tensor& g) { return std::vector<Tensor>{g}; });
}

Tensor Tensor::squeeze(int64_t d) const {
  d = wrap_dim(d, dim(), "squeeze");
  if (shape()[d] != 1)
    throw std::invalid_argument("squeeze: dimension " + std::to_string(d) + " of " + shape_str(shape()) + " is not 1");
  Shape new_shape = shape(), new_strides = strides();
  new_shape.erase(new_shape.begin() + d);
  new_strides.erase(new_strides.begin() + d);
  Tensor out = make_view(*this, new_shape, new_strides, offset());
  return record("squeeze", out, {*this}, [d](const Tensor& g) { return std::vector<Tensor>{g.unsqueeze(d)}; });
}

Tensor Tensor::unsqueeze(int64_t d) const {
  d = wrap_dim(d, dim() + 1, "unsqueeze");
  Shape new_shape = shape(), new_strides = strides();
  const int64_t stride = d < dim() ? strides()[d] * shape()[d] : 1;
  new_shape.insert(new_shape.begin() + d, 1);
  new_strides.insert(new_strides.begin() + d, stride);
  Tensor out = make_view(*this, new_shape, new_strides, offset());
  return record("unsqueeze", out, {*this}, [d](const Tensor& g) { return std::vector<Tensor>{g.squeeze(d)}; });
}

Tensor Tensor::flatten(int64_t start, int64_t end) const {
  if (dim() == 0) return reshape({1});
  start = wrap_dim(start, dim(), "flatten");
  end = wrap_dim(end, dim(), "flatten");
  Shape new_shape(shape().begin(), shape().begin() + start);
  int64_t merged = 1;
  for (int64_t i = start; i <= end; ++i) merged *= shape()[i];
  new_shape.push_back(merged);
  new_shape.insert(new_shape.end(), shape().begin() + end + 1, shape().end());
  return reshape(new_shape);
}

}  // namespace rag6d
