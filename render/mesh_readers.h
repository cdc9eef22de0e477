#pragma once
// The format-specific readers behind load_mesh (render/mesh.h); each returns the raw mesh as in the
// file (normals may be empty) and throws std::runtime_error naming the file.
#include <string>

#include "render/mesh.h"

namespace rag6d::detail {

Mesh read_ply(const std::string& path);
Mesh read_gltf(const std::string& path);
Mesh read_with_assimp(const std::string& path);

}  // namespace rag6d::detail
