#pragma once
// Loading named tensors (a converted PyTorch checkpoint) into a module by PyTorch name.
// Strict mode fails on any missing, unexpected or shape-mismatched key, listing them all by name;
// non-strict mode loads every key that matches and reports the rest. As in PyTorch, a batch norm's
// num_batches_tracked absent from the checkpoint (older torchvision files) is no missing key: it
// is set to 0. Values are copied into the existing tensors (converting the dtype), so optimizers
// holding them stay valid.
#include <map>
#include <string>
#include <vector>

#include "nn/module.h"

namespace rag6d::nn {

struct LoadOptions {
  bool strict = true;
  // Checkpoint keys starting with one of these are skipped silently (e.g. "fc." of a torchvision
  // classifier when only the backbone is built).
  std::vector<std::string> ignore_prefixes;
};

struct LoadReport {
  std::vector<std::string> loaded, missing, unexpected;
  std::vector<std::string> reset;       // num_batches_tracked buffers the checkpoint lacks, set to 0
  std::vector<std::string> mismatched;  // "name: checkpoint [a, b] vs module [c, d]"
  bool complete() const { return missing.empty() && unexpected.empty() && mismatched.empty(); }
  std::string summary() const;  // one line per problem kind
};

// `source` names the checkpoint in error messages (usually its path).
LoadReport load_state_dict(Module& module, const std::map<std::string, Tensor>& tensors,
                           const LoadOptions& options = {}, const std::string& source = "state dict");

// The same from a safetensors file.
LoadReport load_state_dict(Module& module, const std::string& safetensors_path, const LoadOptions& options = {});
// Writes module.state_dict() (parameters and buffers) as float32 safetensors, atomically.
void save_state_dict(const Module& module, const std::string& safetensors_path);

}  // namespace rag6d::nn
