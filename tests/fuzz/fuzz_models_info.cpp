// bop/bop_models_info: models_info.json (diameters, boxes, discrete and continuous symmetries).
#include "bop/bop_models_info.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return rag6d::fuzz::parse_input(data, size, "models_info.json",
                                  [](const std::string& path) { rag6d::bop::read_models_info(path); });
}
