#pragma once
// Reverse-mode autograd. An op on inputs that require grad records a Node: a backward function and
// one edge per input. Tensors needed by backward are held as SavedTensor, which remembers the
// storage version so that an in-place change after saving raises a clear error, and keeps only the
// data (never the grad_fn): an op that saves its own output would otherwise own itself through
// output -> grad_fn -> node -> saved output, and its graph would never be freed. backward() visits
// nodes in reverse topological order, accumulates gradients (never assigns), reduces broadcast
// gradients back to each input's shape in one place, and frees each node's saved state after use.
#include <functional>
#include <string>
#include <vector>

#include "core/tensor.h"

namespace rag6d {

class SavedTensor {
 public:
  SavedTensor() = default;
  explicit SavedTensor(const Tensor& t);
  // The saved data, detached from the graph (backward runs without grad); throws when its storage was modified in place
  // since it was saved.
  const Tensor& get(const char* op) const;

 private:
  Tensor tensor_;
  uint64_t version_ = 0;
};

struct Edge {
  std::shared_ptr<Node> fn;          // the producer of a non-leaf input
  std::shared_ptr<TensorImpl> leaf;  // a leaf input that requires grad
  Shape shape;                       // the input's shape: gradients are reduced to it
  bool active() const { return fn || leaf; }
};

// Given the gradient of the op's output, returns one gradient per input (undefined = none).
using BackwardFn = std::function<std::vector<Tensor>(const Tensor& grad_output)>;

struct Node {
  std::string name;
  std::vector<Edge> edges;
  BackwardFn backward;
};

// True while gradients are recorded on this thread (false under NoGradGuard).
bool grad_enabled();

class NoGradGuard {
 public:
  NoGradGuard();
  ~NoGradGuard();
  NoGradGuard(const NoGradGuard&) = delete;
  NoGradGuard& operator=(const NoGradGuard&) = delete;

 private:
  bool previous_;
};

// True when grad mode is on and any input requires grad.
bool needs_grad(std::initializer_list<const Tensor*> inputs);
bool needs_grad(const std::vector<Tensor>& inputs);

// Attaches a node computing `backward` to `output` when any input requires grad; returns output.
Tensor record(const char* name, Tensor output, const std::vector<Tensor>& inputs, BackwardFn backward);

// Sums a broadcast gradient back to `shape` (the inverse of broadcasting).
Tensor sum_to_shape(const Tensor& grad, const Shape& shape);

void run_backward(const Tensor& root, const Tensor& grad_root, bool retain_graph);

}  // namespace rag6d
