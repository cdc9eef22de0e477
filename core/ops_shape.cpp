// Concatenation and splitting. Splits are views (slices) of the input.
#include <stdexcept>

#include "core/autograd.h"
#include "core/ops.h"

namespace rag6d {

Tensor cat(const std::vector<Tensor>& tensors, int64_t dim) {
  if (tensors.empty()) throw std::invalid_argument("cat: no tensors");
  const Tensor& first = tensors[0];
  dim = wrap_dim(dim, first.dim(), "cat");
  Shape out_shape = first.shape();
  out_shape[dim] = 0;
  for (const Tensor& t : tensors) {
    bool compatible = t.dim() == first.dim() && t.dtype() == first.dtype();
    for (int64_t d = 0; compatible && d < t.dim(); ++d) compatible = d == dim || t.shape()[d] == first.shape()[d];
    if (!compatible)
      throw std::invalid_argument("cat: " + shape_str(t.shape()) + " (" + dtype_name(t.dtype()) + ") does not match " +
                                  shape_str(first.shape()) + " (" + dtype_name(first.dtype()) + ") outside dimension " +
                                  std::to_string(dim));
    out_shape[dim] += t.shape()[dim];
  }
  Tensor out = Tensor::empty(out_shape, first.dtype());
  std::vector<int64_t> starts;
  {
    NoGradGuard no_grad;
    int64_t start = 0;
    for (const Tensor& t : tensors) {
      starts.push_back(start);
      out.slice(dim, start, start + t.shape()[dim]).copy_(t);
      start += t.shape()[dim];
    }
  }
  std::vector<int64_t> lengths;
  for (const Tensor& t : tensors) lengths.push_back(t.shape()[dim]);
  return record("cat", out, tensors, [=](const Tensor& g) {
    std::vector<Tensor> grads;
    for (size_t i = 0; i < starts.size(); ++i) grads.push_back(g.slice(dim, starts[i], starts[i] + lengths[i]));
    return grads;
  });
}

Tensor stack(const std::vector<Tensor>& tensors, int64_t dim) {
  if (tensors.empty()) throw std::invalid_argument("stack: no tensors");
  dim = wrap_dim(dim, tensors[0].dim() + 1, "stack");
  std::vector<Tensor> expanded;
  for (const Tensor& t : tensors) {
    if (t.shape() != tensors[0].shape())
      throw std::invalid_argument("stack: shapes differ: " + shape_str(t.shape()) + " and " +
                                  shape_str(tensors[0].shape()));
    expanded.push_back(t.unsqueeze(dim));
  }
  return cat(expanded, dim);
}

std::vector<Tensor> split(const Tensor& x, const std::vector<int64_t>& sizes, int64_t dim) {
  dim = wrap_dim(dim, x.dim(), "split");
  int64_t total = 0;
  for (int64_t s : sizes) total += s;
  if (total != x.shape()[dim])
    throw std::invalid_argument("split: sizes add up to " + std::to_string(total) + " but dimension " +
                                std::to_string(dim) + " of " + shape_str(x.shape()) + " is " +
                                std::to_string(x.shape()[dim]));
  std::vector<Tensor> parts;
  int64_t start = 0;
  for (int64_t s : sizes) {
    parts.push_back(x.slice(dim, start, start + s));
    start += s;
  }
  return parts;
}

std::vector<Tensor> chunk(const Tensor& x, int64_t chunks, int64_t dim) {
  dim = wrap_dim(dim, x.dim(), "chunk");
  const int64_t n = x.shape()[dim];
  if (chunks < 1 || n % chunks != 0)
    throw std::invalid_argument("chunk: dimension " + std::to_string(dim) + " of " + shape_str(x.shape()) +
                                " does not split into " + std::to_string(chunks) + " equal chunks");
  return split(x, std::vector<int64_t>(chunks, n / chunks), dim);
}

}  // namespace rag6d
