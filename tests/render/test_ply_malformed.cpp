// PLY files that once crashed or misled the reader (found by reading the code and by
// tests/fuzz/fuzz_ply): each must fail with one error naming the file.
#include <catch2/catch.hpp>

#include <cstring>
#include <fstream>

#include "render/mesh.h"
#include "test_data.h"

using namespace rag6d;
using Catch::Contains;
namespace fs = std::filesystem;

namespace {

const char* const kTriangleHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

std::string write_ply(const fs::path& dir, const std::string& text) {
  const std::string path = (dir / "model.ply").string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

}  // namespace

TEST_CASE("malformed PLY: bad counts, indices and coordinates are errors, not crashes", "[mesh]") {
  const fs::path dir = test::temp_dir("ply_malformed");
  SECTION("a vertex count far beyond the file is refused before allocating") {
    const std::string path = write_ply(dir,
                                       "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000000\n"
                                       "property float x\nproperty float y\nproperty float z\nend_header\n");
    CHECK_THROWS_WITH(load_mesh(path), Contains(path) && Contains("announces 4000000000000 rows"));
  }
  SECTION("an element with rows but no properties") {
    const std::string path = write_ply(dir, std::string("ply\nformat ascii 1.0\nelement junk 9000000000000000\n") +
                                                "element vertex 0\nproperty float x\nend_header\n");
    CHECK_THROWS_WITH(load_mesh(path), Contains(path) && Contains("element 'junk'") && Contains("no properties"));
  }
  SECTION("a second vertex element would leave faces pointing past the vertices") {
    const std::string path = write_ply(dir, std::string(kTriangleHeader, std::strlen(kTriangleHeader) - 11) +
                                                "element vertex 1\nproperty float x\nproperty float y\n"
                                                "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n5 5 5\n");
    CHECK_THROWS_WITH(load_mesh(path), Contains(path) && Contains("element 'vertex' appears twice"));
  }
  SECTION("a NaN or fractional vertex index") {
    for (const char* index : {"nan", "1.5", "-inf"}) {
      const std::string path =
          write_ply(dir, std::string(kTriangleHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 " + index + " 2\n");
      CHECK_THROWS_WITH(load_mesh(path), Contains(path) && Contains("face 0 refers to vertex"));
    }
  }
  SECTION("a NaN list length") {
    const std::string path = write_ply(dir, std::string(kTriangleHeader) + "0 0 0\n1 0 0\n0 1 0\nnan 0 1 2\n");
    CHECK_THROWS_WITH(load_mesh(path), Contains(path) && Contains("invalid list length"));
  }
  SECTION("a non-finite vertex coordinate") {
    const std::string path = write_ply(dir, std::string(kTriangleHeader) + "0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n");
    CHECK_THROWS_WITH(load_mesh(path),
                      Contains(path) && Contains("vertex 1 has a coordinate that is not a finite float"));
  }
  SECTION("a folder or an empty file") {
    fs::create_directories(dir / "folder.ply");
    CHECK_THROWS_WITH(load_mesh((dir / "folder.ply").string()), Contains("folder.ply: is a folder"));
    const std::string path = write_ply(dir, "");
    CHECK_THROWS_WITH(load_mesh(path), path + ": the file is empty, expected a PLY model");
  }
  fs::remove_all(dir);
}
