#include <catch2/catch.hpp>

#include <filesystem>

#include "render/ply_writer.h"
#include "test_data.h"

using namespace rag6d;

TEST_CASE("save_ply round-trips geometry, normals and colours through load_mesh") {
  Mesh m;
  m.vertices = {{0, 0, 0}, {10, 0, 0}, {0, 20, 0}, {0, 0, 30}};
  m.normals = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.colors = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.5f, 0.5f, 0.5f}};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  const auto dir = test::temp_dir("ply_writer");
  const std::string path = (dir / "obj_000001.ply").string();
  save_ply(path, m);
  const Mesh r = load_mesh(path);
  REQUIRE(r.vertices.size() == 4);
  REQUIRE(r.faces.size() == 4);
  CHECK(r.vertices[3].isApprox(m.vertices[3]));
  CHECK(r.normals[1].isApprox(m.normals[1]));
  CHECK(r.faces[3] == m.faces[3]);
  REQUIRE(r.has_colors());
  CHECK(std::abs(r.colors[3].x() - 128.0f / 255.0f) < 1e-6f);  // stored as uchar

  Mesh bad = m;
  bad.faces.push_back({0, 1, 7});
  CHECK_THROWS_WITH(save_ply(path, bad), Catch::Contains("out of range"));
  std::filesystem::remove_all(dir);
}
