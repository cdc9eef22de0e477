#include "core/autograd.h"

#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "core/ops.h"

namespace rag6d {

namespace {
thread_local bool g_grad_enabled = true;
}

bool grad_enabled() { return g_grad_enabled; }

NoGradGuard::NoGradGuard() : previous_(g_grad_enabled) { g_grad_enabled = false; }
NoGradGuard::~NoGradGuard() { g_grad_enabled = previous_; }

SavedTensor::SavedTensor(const Tensor& t)
    : tensor_(t.defined() ? t.detach() : Tensor()), version_(t.defined() ? t.storage()->version : 0) {}

const Tensor& SavedTensor::get(const char* op) const {
  if (tensor_.defined() && tensor_.storage()->version != version_)
    throw std::runtime_error(std::string("autograd: a tensor of shape ") + shape_str(tensor_.shape()) + " saved by " +
                             op +
                             " for backward was modified in place afterwards; clone it before the in-place change");
  return tensor_;
}

bool needs_grad(std::initializer_list<const Tensor*> inputs) {
  if (!g_grad_enabled) return false;
  for (const Tensor* t : inputs)
    if (t->defined() && t->requires_grad()) return true;
  return false;
}

bool needs_grad(const std::vector<Tensor>& inputs) {
  if (!g_grad_enabled) return false;
  for (const Tensor& t : inputs)
    if (t.defined() && t.requires_grad()) return true;
  return false;
}

Tensor record(const char* name, Tensor output, const std::vector<Tensor>& inputs, BackwardFn backward) {
  if (!needs_grad(inputs)) return output;
  auto node = std::make_shared<Node>();
  node->name = name;
  node->edges.reserve(inputs.size());
  for (const Tensor& in : inputs) {
    Edge e;
    if (in.defined() && in.requires_grad()) {
      if (in.grad_fn())
        e.fn = in.grad_fn();
      else
        e.leaf = in.impl_ptr();
      e.shape = in.shape();
    }
    node->edges.push_back(std::move(e));
  }
  node->backward = std::move(backward);
  output.impl()->grad_fn = std::move(node);
  output.impl()->requires_grad = true;
  return output;
}

Tensor sum_to_shape(const Tensor& grad, const Shape& shape) {
  if (grad.shape() == shape) return grad;
  const int64_t lead = grad.dim() - static_cast<int64_t>(shape.size());
  if (lead < 0)
    throw std::logic_error("sum_to_shape: gradient " + shape_str(grad.shape()) + " has lower rank than " +
                           shape_str(shape));
  std::vector<int64_t> dims;
  for (int64_t d = 0; d < grad.dim(); ++d) {
    const bool leading = d < lead;
    if (leading || (shape[d - lead] == 1 && grad.shape()[d] != 1))
      dims.push_back(d);
    else if (!leading && shape[d - lead] != grad.shape()[d])
      throw std::logic_error("sum_to_shape: cannot reduce " + shape_str(grad.shape()) + " to " + shape_str(shape));
  }
  Tensor reduced = sum(grad, dims, /*keepdim=*/true);
  return reduced.reshape(shape);
}

namespace {

// Nodes reachable from root, ordered so that every node comes before the nodes it depends on.
std::vector<Node*> topological_order(Node* root) {
  std::vector<Node*> order;
  std::unordered_set<Node*> visited;
  std::vector<std::pair<Node*, size_t>> stack{{root, 0}};
  visited.insert(root);
  while (!stack.empty()) {
    auto& [node, next] = stack.back();
    if (next < node->edges.size()) {
      Node* child = node->edges[next++].fn.get();
      if (child && visited.insert(child).second) stack.push_back({child, 0});
    } else {
      order.push_back(node);
      stack.pop_back();
    }
  }
  return {order.rbegin(), order.rend()};
}

void accumulate(std::unordered_map<Node*, Tensor>& grads, Node* node, const Tensor& g) {
  auto it = grads.find(node);
  if (it == grads.end())
    grads.emplace(node, g);
  else
    it->second = add(it->second, g);
}

void accumulate_leaf(TensorImpl* leaf, const Tensor& g) {
  // The stored gradient never aliases a tensor of the graph: it is a fresh contiguous copy.
  if (leaf->grad)
    leaf->grad = add(Tensor(leaf->grad), g).impl_ptr();
  else
    leaf->grad = g.to(leaf->dtype).clone().impl_ptr();
}

}  // namespace

void run_backward(const Tensor& root, const Tensor& grad_root, bool retain_graph) {
  if (!root.requires_grad())
    throw std::logic_error("backward: the tensor does not require grad (no input of its graph requires grad)");
  Tensor seed = grad_root;
  if (!seed.defined()) {
    if (root.numel() != 1)
      throw std::invalid_argument("backward: a gradient is needed for a non-scalar output of shape " +
                                  shape_str(root.shape()));
    seed = ones(root.shape(), root.dtype());
  } else if (seed.shape() != root.shape()) {
    throw std::invalid_argument("backward: gradient shape " + shape_str(seed.shape()) + " differs from output " +
                                shape_str(root.shape()));
  }
  NoGradGuard no_grad;
  if (!root.grad_fn()) {
    accumulate_leaf(root.impl(), seed);
    return;
  }
  std::unordered_map<Node*, Tensor> grads;
  grads.emplace(root.grad_fn().get(), seed);
  for (Node* node : topological_order(root.grad_fn().get())) {
    auto it = grads.find(node);
    if (it == grads.end()) continue;
    const Tensor g = std::move(it->second);
    grads.erase(it);
    if (!node->backward)
      throw std::logic_error(std::string("backward: the graph through ") + node->name +
                             " was already freed; pass retain_graph = true to backward twice");
    std::vector<Tensor> input_grads = node->backward(g);
    if (!retain_graph) node->backward = nullptr;  // frees the saved tensors
    for (size_t i = 0; i < node->edges.size() && i < input_grads.size(); ++i) {
      const Edge& e = node->edges[i];
      if (!e.active() || !input_grads[i].defined()) continue;
      const Tensor gi = sum_to_shape(input_grads[i], e.shape);
      if (e.fn)
        accumulate(grads, e.fn.get(), gi);
      else
        accumulate_leaf(e.leaf.get(), gi);
    }
  }
}

}  // namespace rag6d
