#pragma once
// The op benchmark cases of rag6d-bench (bench/cases.json): a JSON list of {"name", "op", shapes
// and options, "backward"}. Ops: matmul (a, b), conv2d (x, w, stride, pad, groups; no bias),
// conv1d (x, w), attention (q (B, H, Nq, d), k (B, H, Nk, d), v shaped like k; scale d^-1/2),
// vit_block (x (B, L, D), heads, mlp_ratio: the DINOv2 pre-norm block with GELU MLP, forward
// only), layernorm (x, weight and bias over the last dimension), siren (x, widths, omega0: a sine
// after every linear layer but the last), infonce (q (B, Nq, E), k (B, Nk, E): the cross-entropy
// of q k^T over the k axis with index 0 the positive), upsample_bilinear (x, align_corners; x2).
// Each case is timed forward, plus backward of the sum of the output (infonce: of the loss) when
// "backward" is true, with float32 random inputs, after warm-up.
#include <nlohmann/json.hpp>
#include <string>

#include "bench/timing.h"

namespace rag6d::bench {

struct CaseResult {
  std::string name;
  Timing forward;  // forward alone
  Timing total;    // forward + backward when the case asks for backward, else forward
  bool backward = false;
};

// Runs one case; throws std::runtime_error naming the case and the missing or bad key.
CaseResult run_case(const nlohmann::json& c, int repeat);

}  // namespace rag6d::bench
