#pragma once
// Writes a mesh as a binary little-endian PLY in the layout of BOP models: x y z nx ny nz,
// red green blue (uchar) when coloured, texture_u texture_v with "comment TextureFile" when
// textured, and triangle faces. The write is atomic (temp file + rename).
#include <string>

#include "render/mesh.h"

namespace rag6d {

// A textured mesh's texture image is written next to the PLY as <stem>.png.
void save_ply(const std::string& path, const Mesh& mesh);

}  // namespace rag6d
