// bop/bop_camera: camera.json of a BOP dataset.
#include "bop/bop_camera.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return rag6d::fuzz::parse_input(data, size, "camera.json",
                                  [](const std::string& path) { rag6d::bop::read_camera(path); });
}
