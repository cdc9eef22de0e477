// core/safetensors: the header length, the JSON header, dtypes, shapes, offsets and the data buffer.
#include <cstdlib>

#include "core/safetensors.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return rag6d::fuzz::parse_input(data, size, "input.safetensors", [](const std::string& path) {
    rag6d::SafetensorsMetadata metadata;
    for (const auto& [name, tensor] : rag6d::load_safetensors(path, &metadata))
      if (!tensor.is_contiguous()) std::abort();  // every loaded tensor owns a dense buffer
  });
}
