// bop/bop_targets: test_targets_bop19.json (per object) and test_targets_bop24.json (per image).
#include "bop/bop_targets.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return rag6d::fuzz::parse_input(data, size, "test_targets_bop19.json",
                                  [](const std::string& path) { rag6d::bop::read_targets(path); });
}
