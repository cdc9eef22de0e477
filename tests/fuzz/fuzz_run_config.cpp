// train/run_config: a run config JSON, checked strictly against the schema and the value ranges.
#include "fuzz_input.h"
#include "train/run_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return rag6d::fuzz::parse_input(data, size, "config.json",
                                  [](const std::string& path) { rag6d::load_run_config(path); });
}
