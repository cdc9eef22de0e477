#include "nn/state_dict.h"

#include <set>
#include <stdexcept>

#include "core/autograd.h"
#include "core/safetensors.h"
#include "nn/batchnorm_folding.h"

namespace rag6d::nn {

namespace {
std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

bool ignored(const std::string& key, const std::vector<std::string>& prefixes) {
  for (const auto& p : prefixes)
    if (key.rfind(p, 0) == 0) return true;
  return false;
}

// A batch norm's step counter, which checkpoints written before PyTorch 0.4.1 do not have.
bool is_batch_counter(const Module::Slot& slot) {
  const std::string suffix = "num_batches_tracked";
  const std::string& n = slot.name;
  return !slot.is_parameter && n.size() >= suffix.size() &&
         n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0 &&
         (n.size() == suffix.size() || n[n.size() - suffix.size() - 1] == '.');
}
}  // namespace

std::string LoadReport::summary() const {
  std::string s;
  if (!missing.empty()) s += "missing keys: " + join(missing) + "\n";
  if (!unexpected.empty()) s += "unexpected keys: " + join(unexpected) + "\n";
  if (!mismatched.empty()) s += "shape mismatches: " + join(mismatched) + "\n";
  return s;
}

LoadReport load_state_dict(Module& module, const std::map<std::string, Tensor>& tensors, const LoadOptions& options,
                           const std::string& source) {
  if (has_folded_batchnorm(module))
    throw std::logic_error(source + ": cannot load into a network whose batch norms are folded (fold after loading)");
  LoadReport report;
  std::set<std::string> known;
  std::vector<std::pair<Tensor*, const Tensor*>> copies;
  std::vector<Tensor*> counters_to_reset;
  for (const Module::Slot& slot : module.named_slots()) {
    known.insert(slot.name);
    const auto it = tensors.find(slot.name);
    if (it == tensors.end() && is_batch_counter(slot)) {
      counters_to_reset.push_back(slot.tensor);
      report.reset.push_back(slot.name);
    } else if (it == tensors.end()) {
      report.missing.push_back(slot.name);
    } else if (it->second.shape() != slot.tensor->shape()) {
      report.mismatched.push_back(slot.name + ": checkpoint " + shape_str(it->second.shape()) + " vs module " +
                                  shape_str(slot.tensor->shape()));
    } else {
      copies.emplace_back(slot.tensor, &it->second);
      report.loaded.push_back(slot.name);
    }
  }
  for (const auto& [name, t] : tensors)
    if (!known.count(name) && !ignored(name, options.ignore_prefixes)) report.unexpected.push_back(name);

  if (options.strict && !report.complete())
    throw std::runtime_error(source + ": does not match the module (strict load):\n" + report.summary());
  NoGradGuard no_grad;
  for (auto& [dst, src] : copies) dst->copy_(*src);
  for (Tensor* counter : counters_to_reset) counter->fill_(0);
  return report;
}

LoadReport load_state_dict(Module& module, const std::string& safetensors_path, const LoadOptions& options) {
  return load_state_dict(module, load_safetensors(safetensors_path), options, safetensors_path);
}

void save_state_dict(const Module& module, const std::string& safetensors_path) {
  if (has_folded_batchnorm(module))
    throw std::logic_error(safetensors_path +
                           ": a network with folded batch norms is for inference only; save it unfolded");
  std::map<std::string, Tensor> tensors;
  for (const auto& [name, t] : module.state_dict()) tensors[name] = t.detach().to(DType::F32);
  save_safetensors(safetensors_path, tensors);
}

}  // namespace rag6d::nn
