#pragma once
// Reading and writing the safetensors format (https://github.com/huggingface/safetensors):
//   8 bytes   little-endian u64 N, the header length
//   N bytes   JSON: {"name": {"dtype": "F32", "shape": [2, 3], "data_offsets": [begin, end]}, ...,
//             "__metadata__": {"key": "value", ...}}  (optional string map)
//   rest      the data buffer; offsets are relative to its start, tensors tile it without gaps
// Loading accepts F32, F64, F16, BF16 and the integer I64 and I32 (PyTorch's num_batches_tracked
// is int64); everything but F64 becomes float32 (integers exactly up to 2^24). Saving writes F32/F64.
// A malformed file fails with one std::runtime_error naming the file and what is wrong.
#include <map>
#include <string>

#include "core/tensor.h"

namespace rag6d {

using SafetensorsMetadata = std::map<std::string, std::string>;

// All tensors of the file by name (contiguous, not requiring grad). When metadata is given, it
// receives the `__metadata__` map (empty when the file has none).
std::map<std::string, Tensor> load_safetensors(const std::string& path, SafetensorsMetadata* metadata = nullptr);

// Writes atomically (core/atomic_file.h: a temporary file, then rename), so a failed save never
// leaves a half-written file at `path`.
void save_safetensors(const std::string& path, const std::map<std::string, Tensor>& tensors,
                      const SafetensorsMetadata& metadata = {});

}  // namespace rag6d
