// bop/bop_scene: scene_gt.json of a BOP scene.
#include "bop/bop_scene.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return rag6d::fuzz::parse_input(data, size, "scene_gt.json",
                                  [](const std::string& path) { rag6d::bop::read_scene_gt(path); });
}
