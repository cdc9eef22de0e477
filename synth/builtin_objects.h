#pragma once
// The built-in CAD set behind `rag6d objects`: small procedural objects, asymmetric in shape and
// colour, 50-250 mm, so that the quickstart needs no download. Each is a closed, watertight
// surface (a deformed superquadric) with per-vertex colour patterns.
#include <string>
#include <vector>

#include "render/mesh.h"

namespace rag6d {

struct BuiltinObject {
  int id = 0;        // BOP object id (1-based)
  std::string name;  // a readable name for logs and docs
  Mesh mesh;         // millimetres, centred near the origin
};

// The objects, in id order. `resolution` is the grid size per cube face of the base surface
// (the vertex count grows as 6 * resolution^2).
std::vector<BuiltinObject> builtin_objects(int resolution = 40);

}  // namespace rag6d
