#pragma once
// Loading a PyTorch parity fixture (written by tools/make_parity_fixtures.py) and comparing our
// outputs and gradients with it. The loss is sum over outputs of sum(output * proj.<output>).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <string>

#include "core/ops.h"
#include "core/safetensors.h"
#include "nn/state_dict.h"
#include "test_data.h"

namespace rag6d::test {

constexpr double kParityTolerance = 1e-4;  // relative to the reference tensor's largest magnitude

class ParityFixture {
 public:
  explicit ParityFixture(const std::string& name)
      : path_(source_dir() + "/tests/fixtures/" + name + ".safetensors"), tensors_(load_safetensors(path_)) {}

  const Tensor& get(const std::string& key) const {
    const auto it = tensors_.find(key);
    if (it == tensors_.end()) FAIL("fixture " << path_ << " has no tensor " << key);
    return it->second;
  }
  bool has(const std::string& key) const { return tensors_.count(key) > 0; }

  // Every "param.*" entry, loaded strictly into the module.
  void load_params(nn::Module& module, const std::vector<std::string>& ignore = {}) const {
    std::map<std::string, Tensor> params;
    for (const auto& [key, t] : tensors_)
      if (key.rfind("param.", 0) == 0) params[key.substr(6)] = t;
    nn::LoadOptions options;
    options.ignore_prefixes = ignore;
    nn::load_state_dict(module, params, options, path_);
  }

  // A fresh leaf requiring grad holding input.<name>.
  Tensor input(const std::string& name) const { return get("input." + name).clone().requires_grad_(); }

  // Checks outputs and the buffers after the forward pass (running statistics), back-propagates
  // the fixture's loss, then checks the input gradients and every stored parameter gradient.
  void check(nn::Module& module, const std::map<std::string, Tensor>& outputs,
             const std::map<std::string, Tensor>& inputs) const {
    Tensor loss;
    for (const auto& [name, out] : outputs) {
      check_close("output." + name, out);
      const Tensor term = sum(mul(out, get("proj." + name)));
      loss = loss.defined() ? add(loss, term) : term;
    }
    for (const auto& [name, b] : module.named_buffers()) check_close("after." + name, b);
    loss.backward();
    for (const auto& [name, in] : inputs) check_close("grad.input." + name, in.grad());
    for (const auto& [name, p] : module.named_parameters())
      if (has("grad.param." + name)) check_close("grad.param." + name, p.grad());
  }

  void check_close(const std::string& key, const Tensor& actual) const {
    const Tensor& expected = get(key);
    INFO(path_ << " " << key);
    REQUIRE(actual.defined());
    REQUIRE(actual.shape() == expected.shape());
    const std::vector<double> a = actual.to_doubles(), e = expected.to_doubles();
    double scale = 0, err = 0;
    for (size_t i = 0; i < e.size(); ++i) {
      scale = std::max(scale, std::abs(e[i]));
      err = std::max(err, std::abs(a[i] - e[i]));
    }
    const double relative = err / std::max(scale, 1e-12);
    CHECK(relative <= kParityTolerance);
  }

 private:
  std::string path_;
  std::map<std::string, Tensor> tensors_;
};

}  // namespace rag6d::test
