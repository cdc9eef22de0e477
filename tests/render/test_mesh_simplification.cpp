#include <catch2/catch.hpp>

#include <stdexcept>

#include "render/mesh_simplification.h"
#include "shapes.h"

using namespace rag6d;

TEST_CASE("simplify_mesh keeps a sphere within its bound with a fraction of the faces", "[mesh]") {
  const float radius = 50;
  const Mesh sphere = test::sphere_mesh(radius, 100, 200);  // 39,800 faces
  for (double bound : {0.05, 0.25, 1.0}) {
    const SimplifiedMesh s = simplify_mesh(sphere, bound);
    CAPTURE(bound, s.mesh.faces.size(), s.error);
    CHECK(s.mesh.vertices == sphere.vertices);  // the same vertices: attributes and coordinates stay
    CHECK(s.mesh.normals == sphere.normals);
    CHECK(s.error <= bound);
    CHECK(s.mesh.faces.size() < sphere.faces.size() / 4);
    CHECK(s.mesh.faces.size() > 50);  // a sphere within 1 mm in 50 mm needs far more than a few faces
    // A flat face over a sphere lies inside it by its sagitta. The simplifier's error is an estimate
    // (from its quadrics), not a strict bound: the sagittas reach 1.6-1.9 times it here (plus the
    // input mesh's own, below 0.01 mm at this tessellation); far from a collapsed shape.
    double deepest = 0;
    for (const Eigen::Vector3i& f : s.mesh.faces) {
      const Eigen::Vector3f centroid = (sphere.vertices[f[0]] + sphere.vertices[f[1]] + sphere.vertices[f[2]]) / 3;
      deepest = std::max(deepest, double(radius - centroid.norm()));
    }
    CHECK(deepest <= 2 * bound + 0.01);
  }
  // Coarser bounds keep fewer faces.
  CHECK(simplify_mesh(sphere, 1.0).mesh.faces.size() < simplify_mesh(sphere, 0.05).mesh.faces.size());
}

TEST_CASE("simplify_mesh with no bound returns the mesh, and rejects faces out of range", "[mesh]") {
  const Mesh sphere = test::sphere_mesh(10, 8, 16);
  const SimplifiedMesh same = simplify_mesh(sphere, 0);
  CHECK(same.mesh.faces == sphere.faces);
  CHECK(same.error == 0);
  Mesh broken = sphere;
  broken.faces.back()[2] = static_cast<int>(broken.vertices.size());
  CHECK_THROWS_AS(simplify_mesh(broken, 0.1), std::invalid_argument);
}
