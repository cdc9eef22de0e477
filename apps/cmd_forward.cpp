// rag6d forward: runs one encoder (a dinov2 or resnet JSON block, SPEC §3, parsed and built exactly
// as the run configs' encoders: models/encoders.h) in eval mode on the tensor `x` of a safetensors
// file and writes its named features: the way to check that converted PyTorch weights reproduce
// PyTorch's numbers (docs/weights.md).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "apps/commands.h"
#include "core/atomic_file.h"
#include "core/autograd.h"
#include "core/log.h"
#include "core/safetensors.h"
#include "core/strict_json.h"
#include "models/encoders.h"

namespace rag6d::cli {

namespace {

Tensor read_input(const std::string& path) {
  const auto tensors = load_safetensors(path);
  const auto it = tensors.find("x");
  if (it == tensors.end())
    throw std::runtime_error(path + ": no tensor named \"x\" (expected the input batch (N, 3, H, W))");
  if (it->second.dim() != 4 || it->second.size(1) != 3)
    throw std::runtime_error(path + ": \"x\" has shape " + shape_str(it->second.shape()) + ", expected (N, 3, H, W)");
  return it->second.to(DType::F32);
}

int run_forward(const Args& args) {
  const std::string module_path = args.get("module");
  const EncoderBlock block = parse_encoder_block(read_json_file(module_path), module_path);
  const Tensor x = read_input(args.get("input"));
  check_output_file(args.get("output"));
  const bool dinov2 = block.arch == "dinov2";
  if (dinov2 ? block.vit.weights.empty() : block.resnet.weights.empty())
    warn_once(random_weights_warning({"the " + (dinov2 ? encoder_name(block.vit) : encoder_name(block.resnet))}));
  auto encoder = make_encoder(block, std::filesystem::path(module_path).parent_path().string());
  encoder->eval();

  const auto start = std::chrono::steady_clock::now();
  std::map<std::string, Tensor> features;
  {
    NoGradGuard no_grad;
    for (auto& [name, t] : encoder->named_features(x)) features[name] = t.contiguous();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  save_safetensors(args.get("output"), features, {{"module", module_path}, {"arch", block.arch}});
  for (const auto& [name, t] : features) std::printf("%-20s %s\n", name.c_str(), shape_str(t.shape()).c_str());
  std::printf("wrote %s (%s encoder, %lld parameters, forward %.2f s)\n", args.get("output").c_str(),
              block.arch.c_str(), static_cast<long long>(encoder->num_parameters()), seconds);
  return 0;
}

}  // namespace

extern const Command cmd_forward{
    "forward",
    "run one encoder (dinov2 or resnet JSON block) on a safetensors input and write its features",
    {
        {"module", "FILE", "encoder JSON block (SPEC §3); its \"weights\" path is relative to this file", "", true},
        {"input", "FILE", "safetensors file with the input batch \"x\" (N, 3, H, W), float32", "", true},
        {"output", "FILE",
         "safetensors file to write: x_norm_clstoken, x_norm_patchtokens (dinov2) or conv1, layer1..layer4, pool "
         "(resnet)",
         "", true},
    },
    run_forward,
};

}  // namespace rag6d::cli
