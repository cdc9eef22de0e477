#include "train/data_parallel.h"

#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/autograd.h"
#include "nn/norm.h"
#include "nn/state_dict.h"
#include "train/data_loader.h"

namespace rag6d {

namespace {

constexpr int64_t kBucketFloats = int64_t{1} << 20;  // 4 MB: few collectives, little extra memory

using TensorMap = std::map<std::string, Tensor>;

// The bytes of a contiguous tensor.
const char* bytes_of(const Tensor& c) {
  return c.dtype() == DType::F32 ? reinterpret_cast<const char*>(c.data<float>())
                                 : reinterpret_cast<const char*>(c.data<double>());
}

uint64_t fnv1a(const void* data, size_t n, uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

// The model's and the optimizer's state and the step as bytes: the header length (8 bytes), a JSON
// header naming each tensor's part, name, dtype and shape, then the tensors' data in that order.
std::string pack_state(const TensorMap& model, const TensorMap& optimizer, int64_t step) {
  nlohmann::json header = {{"step", step}, {"tensors", nlohmann::json::array()}};
  std::string data;
  for (const auto* part : {&model, &optimizer})
    for (const auto& [name, t] : *part) {
      const Tensor c = t.detach().contiguous();
      header["tensors"].push_back({part == &model ? 0 : 1, name, static_cast<int>(c.dtype()), c.shape()});
      data.append(bytes_of(c), c.numel() * dtype_size(c.dtype()));
    }
  const std::string h = header.dump();
  const uint64_t n = h.size();
  return std::string(reinterpret_cast<const char*>(&n), sizeof n) + h + data;
}

int64_t unpack_state(const std::string& bytes, TensorMap& model, TensorMap& optimizer) {
  uint64_t n = 0;
  std::memcpy(&n, bytes.data(), sizeof n);
  const nlohmann::json header = nlohmann::json::parse(bytes.substr(sizeof n, n));
  size_t offset = sizeof n + n;
  for (const auto& entry : header.at("tensors")) {
    Tensor t = Tensor::empty(entry.at(3).get<Shape>(), static_cast<DType>(entry.at(2).get<int>()));
    const size_t size = t.numel() * dtype_size(t.dtype());
    std::memcpy(const_cast<char*>(bytes_of(t)), bytes.data() + offset, size);
    offset += size;
    (entry.at(0).get<int>() == 0 ? model : optimizer)[entry.at(1).get<std::string>()] = t;
  }
  return header.at("step").get<int64_t>();
}

}  // namespace

DataParallel::DataParallel(ProcessGroup& group, int global_batch) : group_(group) {
  if (global_batch < group.size())
    throw std::runtime_error("train.batch (" + std::to_string(global_batch) +
                             ") is smaller than the number of processes (" + std::to_string(group.size()) +
                             "): every process needs at least one item of each batch");
  const BatchShard shard = batch_shard(global_batch, group.rank(), group.size());
  weight_ = static_cast<double>(shard.end - shard.begin) / global_batch;
}

void DataParallel::broadcast_state(nn::Module& model, nn::Optimizer& optimizer, int64_t& step) const {
  if (size() == 1) return;
  std::string bytes;
  if (is_root()) {
    TensorMap state;
    for (const auto& [name, t] : model.state_dict()) state[name] = t;
    bytes = pack_state(state, optimizer.state_dict(), step);
  }
  group_.broadcast(bytes, "broadcasting the initial state");
  if (is_root()) return;
  TensorMap model_state, optimizer_state;
  step = unpack_state(bytes, model_state, optimizer_state);
  const nn::LoadReport report = nn::load_state_dict(model, model_state, {}, "rank 0's model");
  if (!report.complete()) throw std::runtime_error("rank 0's model differs from this one: " + report.summary());
  optimizer.load_state_dict(optimizer_state);
}

void DataParallel::broadcast_values(const std::vector<Tensor>& tensors, const char* what) const {
  if (size() == 1) return;
  std::string bytes;
  if (is_root())
    for (const Tensor& t : tensors) bytes.append(static_cast<const char*>(bytes_of(t)), t.numel() * sizeof(float));
  group_.broadcast(bytes, what);
  if (is_root()) return;
  size_t at = 0;
  for (const Tensor& t : tensors) {
    const size_t n = t.numel() * sizeof(float);
    if (at + n > bytes.size()) throw std::runtime_error(std::string("rank 0 sent too few values ") + what);
    std::memcpy(t.data<float>(), bytes.data() + at, n);
    at += n;
  }
}

void DataParallel::require_same(const std::string& value, const std::string& what) const {
  if (!group_.all_equal(fnv1a(value.data(), value.size()), "comparing the run configs"))
    throw std::runtime_error("the processes disagree on " + what);
}

void DataParallel::require_same_parameters(const std::vector<Tensor>& params) const {
  uint64_t h = fnv1a(nullptr, 0);
  for (const Tensor& p : params) {
    const Tensor c = p.detach().contiguous();
    h = fnv1a(bytes_of(c), c.numel() * dtype_size(c.dtype()), h);
  }
  if (!group_.all_equal(h, "comparing the parameters"))
    throw std::runtime_error("the processes' parameters have diverged (their optimizer steps differed)");
}

bool DataParallel::any(bool local) const {
  double votes = local ? 1 : 0;
  group_.sum(&votes, 1, "deciding whether to stop");
  return votes > 0;
}

std::vector<double> DataParallel::batch_means(std::vector<double> shard_means) const {
  if (size() == 1) return shard_means;
  for (double& v : shard_means) v *= weight_;
  group_.sum(shard_means.data(), static_cast<int64_t>(shard_means.size()), "summing the losses");
  return shard_means;
}

void DataParallel::sum_gradients(const std::vector<Tensor>& params) const {
  if (size() == 1) return;
  NoGradGuard no_grad;
  std::vector<float> used(params.size());
  for (size_t i = 0; i < params.size(); ++i) used[i] = params[i].grad().defined() ? 1.f : 0.f;
  group_.sum(used.data(), static_cast<int64_t>(used.size()), "counting the gradients");

  std::vector<Tensor> grads;
  for (size_t i = 0; i < params.size(); ++i) {
    if (used[i] == 0) continue;
    Tensor p = params[i];
    if (p.dtype() != DType::F32) throw std::logic_error("data-parallel training needs float32 parameters");
    if (!p.grad().defined() || !p.grad().is_contiguous())
      p.set_grad(p.grad().defined() ? p.grad().contiguous() : zeros(p.shape()));
    grads.push_back(p.grad());
  }
  // Large gradients are summed in place; the others packed into buckets.
  std::vector<float> bucket;
  std::vector<Tensor> in_bucket;
  auto flush = [&] {
    group_.sum(bucket.data(), static_cast<int64_t>(bucket.size()), "summing the gradients");
    const float* from = bucket.data();
    for (Tensor& g : in_bucket) {
      std::memcpy(g.data<float>(), from, g.numel() * sizeof(float));
      from += g.numel();
      ++g.storage()->version;
    }
    bucket.clear();
    in_bucket.clear();
  };
  for (Tensor& g : grads) {
    if (g.numel() >= kBucketFloats) {
      group_.sum(g.data<float>(), g.numel(), "summing the gradients");
      ++g.storage()->version;
      continue;
    }
    if (static_cast<int64_t>(bucket.size()) + g.numel() > kBucketFloats) flush();
    bucket.insert(bucket.end(), g.data<float>(), g.data<float>() + g.numel());
    in_bucket.push_back(g);
  }
  if (!bucket.empty()) flush();
}

void DataParallel::synchronise_batchnorm(nn::Module& model) const {
  if (size() == 1) return;
  ProcessGroup* group = &group_;
  for (const auto& [name, module] : model.named_modules())
    if (auto* bn = dynamic_cast<nn::BatchNorm*>(module))
      bn->all_sum = [group](double* values, int64_t n) { group->sum(values, n, "summing the batch norm statistics"); };
}

}  // namespace rag6d
