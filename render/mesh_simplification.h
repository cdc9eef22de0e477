#pragma once
// Fewer triangles for nearly the same surface: meshoptimizer's edge-collapse simplifier (quadric
// error) keeps the vertices and their attributes and drops faces while its estimate of the surface's
// displacement stays below `max_error` (model units). The estimate is no strict bound: on a sphere
// the surface moved up to twice it (tests/render/test_mesh_simplification.cpp). Renders whose pixels
// are much coarser (the ground truth of a 64-pixel training crop) then cost a fraction of the full
// mesh's, with the same per-vertex coordinates interpolated over larger triangles.
#include "render/mesh.h"

namespace rag6d {

struct SimplifiedMesh {
  Mesh mesh;         // the input's vertices and attributes, the kept faces
  double error = 0;  // the simplifier's estimate of the surface's displacement, model units
};

// Collapses edges until the next collapse would move the surface by more than max_error (estimated);
// with max_error <= 0 the mesh comes back unchanged. Throws std::invalid_argument for a face index out of range.
SimplifiedMesh simplify_mesh(const Mesh& mesh, double max_error);

}  // namespace rag6d
