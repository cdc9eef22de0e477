// An autograd graph is freed with the last tensor that refers to it: after backward, after a
// backward that throws, and when backward never runs. Ops that save their own output for backward
// are the case to watch: output -> grad_fn -> node -> saved output is a cycle unless the saved
// output is held without its grad_fn.
#include <catch2/catch.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/autograd.h"
#include "core/ops.h"

using namespace rag6d;

namespace {

struct SavesOutput {
  std::string name;
  std::function<Tensor(const Tensor&)> op;
};

// Every op whose backward is computed from its output.
std::vector<SavesOutput> ops_saving_their_output() {
  return {
      {"exp", [](const Tensor& x) { return exp(x); }},
      {"sqrt", [](const Tensor& x) { return sqrt(x); }},
      {"tanh", [](const Tensor& x) { return tanh(x); }},
      {"sigmoid", [](const Tensor& x) { return sigmoid(x); }},
      {"softmax", [](const Tensor& x) { return softmax(x, 1); }},
      {"log_softmax", [](const Tensor& x) { return log_softmax(x, 1); }},
      {"amax", [](const Tensor& x) { return amax(x, {1}); }},
      {"logsumexp", [](const Tensor& x) { return logsumexp(x, {1}); }},
      {"pow", [](const Tensor& x) { return pow(x, x); }},
      {"scaled_dot_product_attention",
       [](const Tensor& x) {
         const Tensor q = x.reshape({1, 1, 2, 3});
         return scaled_dot_product_attention(q, q, q);
       }},
  };
}

Tensor positive_leaf() {
  Tensor x = from_vector({0.5f, 1.0f, 1.5f, 2.0f, 2.5f, 3.0f}, {2, 3});
  x.requires_grad_();
  return x;
}

// What must be gone once the graph's tensors are out of scope.
struct GraphWatch {
  std::weak_ptr<Node> node;
  std::weak_ptr<TensorImpl> output;
  bool expired() const { return node.expired() && output.expired(); }
};

GraphWatch watch(const Tensor& output) {
  REQUIRE(output.grad_fn());
  return {output.grad_fn(), output.impl_ptr()};
}

}  // namespace

TEST_CASE("a graph whose backward never runs is freed with its tensors") {
  const Tensor x = positive_leaf();
  for (const SavesOutput& s : ops_saving_their_output()) {
    INFO(s.name);
    GraphWatch w;
    {
      const Tensor y = s.op(x);
      w = watch(y);
    }
    CHECK(w.expired());
  }
}

TEST_CASE("a graph is freed after backward, also after a retained backward") {
  const Tensor x = positive_leaf();
  for (const bool retain : {false, true}) {
    for (const SavesOutput& s : ops_saving_their_output()) {
      INFO(s.name << (retain ? ", retain_graph" : ""));
      GraphWatch w;
      {
        const Tensor y = s.op(x);
        w = watch(y);
        sum(y).backward({}, retain);
      }
      CHECK(w.expired());
    }
  }
  CHECK(x.grad().defined());
}

TEST_CASE("a graph whose backward throws is freed with its tensors") {
  const Tensor x = positive_leaf();
  for (const SavesOutput& s : ops_saving_their_output()) {
    INFO(s.name);
    GraphWatch w;
    {
      Tensor y = s.op(x);
      w = watch(y);
      const Tensor z = sum(mul(y, y));  // mul saves y too: the in-place change below is caught
      y.fill_(0);
      CHECK_THROWS_WITH(z.backward(), Catch::Contains("modified in place"));
    }
    CHECK(w.expired());
  }
}
