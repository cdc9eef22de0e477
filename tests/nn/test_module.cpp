// Module registry: dotted names, modes, freezing, counts, dtype conversion, state-dict loading.
#include <catch2/catch.hpp>
#include <filesystem>

// First: its unqualified rand() must not see rag6d::rand (core/random.h).
#include "test_data.h"

#include "core/ops.h"
#include "core/safetensors.h"
#include "nn/activation.h"
#include "nn/containers.h"
#include "nn/linear.h"
#include "nn/norm.h"
#include "nn/state_dict.h"

using namespace rag6d;
using namespace rag6d::nn;

namespace {
// A two-level module: fc (Linear 3 -> 2), body = Sequential(Linear 2 -> 2, ReLU, BatchNorm1d(2)).
class Toy : public Module {
 public:
  Toy() {
    scale = ones({2});
    register_parameter("scale", &scale);
    fc = register_module("fc", std::make_shared<Linear>(3, 2));
    body = register_module("body", std::make_shared<Sequential>());
    body->push_back(std::make_shared<Linear>(2, 2, false));
    body->push_back(std::make_shared<ReLU>());
    body->push_back(std::make_shared<BatchNorm1d>(2));
  }
  Tensor scale;
  std::shared_ptr<Linear> fc;
  std::shared_ptr<Sequential> body;
};

std::vector<std::string> names(const std::vector<NamedTensor>& entries) {
  std::vector<std::string> out;
  for (const auto& e : entries) out.push_back(e.first);
  return out;
}
}  // namespace

TEST_CASE("module: dotted names in PyTorch order, indices for Sequential, buffers separate") {
  Toy toy;
  CHECK(names(toy.named_parameters()) ==
        std::vector<std::string>{"scale", "fc.weight", "fc.bias", "body.0.weight", "body.2.weight", "body.2.bias"});
  CHECK(names(toy.named_buffers()) ==
        std::vector<std::string>{"body.2.running_mean", "body.2.running_var", "body.2.num_batches_tracked"});
  CHECK(toy.state_dict().size() == 9);
  CHECK(toy.num_parameters() == 2 + 6 + 2 + 4 + 2 + 2);
  CHECK(&toy.submodule("body.2") == toy.body->children()[2].second.get());
  CHECK_THROWS_WITH(toy.submodule("body.7"), Catch::Contains("no submodule '7'"));
  std::vector<std::string> modules;
  for (auto& [name, m] : toy.named_modules()) modules.push_back(name);
  CHECK(modules == std::vector<std::string>{"", "fc", "body", "body.0", "body.1", "body.2"});
}

TEST_CASE("module: train/eval reach every descendant, freezing a subtree, float64 conversion") {
  Toy toy;
  toy.eval();
  CHECK_FALSE(toy.body->operator[](2).is_training());
  toy.train();
  CHECK(toy.body->operator[](2).is_training());

  toy.body->freeze();
  CHECK(toy.num_trainable_parameters() == 2 + 6 + 2);
  CHECK(toy.fc->weight.requires_grad());
  CHECK_FALSE(toy.body->operator[](0).named_parameters()[0].second.requires_grad());

  toy.to(DType::F64);
  CHECK(toy.fc->weight.dtype() == DType::F64);
  CHECK(toy.fc->weight.requires_grad());
  CHECK(static_cast<BatchNorm1d&>(toy.body->operator[](2)).running_var.dtype() == DType::F64);
}

TEST_CASE("state dict: strict load lists missing, unexpected and mis-shaped keys, non-strict loads the rest") {
  Toy source, target;
  std::map<std::string, Tensor> tensors;
  for (const auto& [name, t] : source.state_dict()) tensors[name] = t.detach().clone();
  tensors.erase("fc.bias");
  tensors["fc.weight"] = zeros({2, 4});
  tensors["head.weight"] = zeros({1});
  tensors["aux.x"] = zeros({1});

  try {
    load_state_dict(target, tensors, {}, "toy.safetensors");
    FAIL("a strict load with bad keys must throw");
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    CHECK_THAT(msg, Catch::Contains("toy.safetensors"));
    CHECK_THAT(msg, Catch::Contains("missing keys: fc.bias"));
    CHECK_THAT(msg, Catch::Contains("unexpected keys: aux.x, head.weight"));
    CHECK_THAT(msg, Catch::Contains("fc.weight: checkpoint [2, 4] vs module [2, 3]"));
  }
  // Nothing was loaded by the failed strict attempt.
  CHECK(target.body->operator[](0).named_parameters()[0].second.to_floats() !=
        source.body->operator[](0).named_parameters()[0].second.to_floats());

  LoadOptions lenient;
  lenient.strict = false;
  lenient.ignore_prefixes = {"aux."};
  const Tensor weight_before = target.fc->weight;
  const LoadReport report = load_state_dict(target, tensors, lenient);
  CHECK(report.missing == std::vector<std::string>{"fc.bias"});
  CHECK(report.unexpected == std::vector<std::string>{"head.weight"});
  CHECK(report.mismatched.size() == 1);
  CHECK(report.loaded.size() == 7);
  CHECK(target.body->operator[](0).named_parameters()[0].second.to_floats() ==
        source.body->operator[](0).named_parameters()[0].second.to_floats());
  CHECK(target.fc->weight.impl() == weight_before.impl());  // copied into, not replaced
}

TEST_CASE("state dict: a checkpoint without num_batches_tracked loads strictly with the counters at 0") {
  Toy source, target;
  auto& bn = static_cast<BatchNorm1d&>(target.body->operator[](2));
  bn.num_batches_tracked.fill_(5);
  std::map<std::string, Tensor> tensors;
  for (const auto& [name, t] : source.state_dict()) tensors[name] = t.detach().clone();
  tensors.erase("body.2.num_batches_tracked");
  const LoadReport report = load_state_dict(target, tensors, {}, "old_torchvision.safetensors");
  CHECK(report.complete());
  CHECK(report.reset == std::vector<std::string>{"body.2.num_batches_tracked"});
  CHECK(bn.num_batches_tracked.item() == 0);

  // Any other buffer is still required.
  tensors.erase("body.2.running_var");
  CHECK_THROWS_WITH(load_state_dict(target, tensors, {}, "old_torchvision.safetensors"),
                    Catch::Contains("missing keys: body.2.running_var"));
}

TEST_CASE("state dict: save and load round trip through safetensors") {
  const auto dir = test::temp_dir("nn_state_dict");
  const std::string path = (dir / "toy.safetensors").string();
  Toy a, b;
  a.scale.set({1}, 4.5);
  save_state_dict(a, path);
  const LoadReport report = load_state_dict(b, path);
  CHECK(report.complete());
  CHECK(b.scale.at({1}) == 4.5);
  CHECK(b.fc->weight.to_floats() == a.fc->weight.to_floats());
  CHECK(load_safetensors(path).at("body.2.num_batches_tracked").shape() == Shape{});
  std::filesystem::remove_all(dir);
}
