// render/ply_reader (through load_mesh): ascii and binary PLY headers, bodies, lists and faces.
#include <cstdlib>

#include "fuzz_input.h"
#include "render/mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return rag6d::fuzz::parse_input(data, size, "model.ply", [](const std::string& path) {
    const rag6d::Mesh mesh = rag6d::load_mesh(path);
    // The invariants every consumer (renderer, evaluation) relies on.
    const int n = static_cast<int>(mesh.vertices.size());
    if (mesh.normals.size() != mesh.vertices.size()) std::abort();
    if (!mesh.colors.empty() && mesh.colors.size() != mesh.vertices.size()) std::abort();
    if (!mesh.uvs.empty() && mesh.uvs.size() != mesh.vertices.size()) std::abort();
    for (const auto& f : mesh.faces)
      for (int k = 0; k < 3; ++k)
        if (f[k] < 0 || f[k] >= n) std::abort();
  });
}
