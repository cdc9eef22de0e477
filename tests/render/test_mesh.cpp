#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <random>

#include "render/mesh.h"
#include "render/mesh_geometry.h"
#include "test_data.h"

using namespace rag6d;
namespace fs = std::filesystem;

namespace {

const int kLmoObjects[] = {1, 5, 6, 8, 9, 10, 11, 12};

std::string lmo_model(const std::string& folder, int id) {
  char name[32];
  std::snprintf(name, sizeof name, "/obj_%06d.ply", id);
  return test::lmo_dir() + "/" + folder + name;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

void write_text(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A tetrahedron with normals and colours as binary PLY of either byte order.
std::string binary_tetrahedron(bool big_endian) {
  std::string s = std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                  "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                  "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
  auto put = [&](const void* p, size_t n) {
    const char* c = static_cast<const char*>(p);
    for (size_t i = 0; i < n; ++i) s += big_endian ? c[n - 1 - i] : c[i];
  };
  const float xyz[4][3] = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, 10}};
  for (int v = 0; v < 4; ++v) {
    put(xyz[v], 4), put(xyz[v] + 1, 4), put(xyz[v] + 2, 4);
    const unsigned char rgb[3] = {255, static_cast<unsigned char>(51 * v), 0};
    s.append(reinterpret_cast<const char*>(rgb), 3);
  }
  const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (const auto& f : faces) {
    s += static_cast<char>(3);
    for (int k = 0; k < 3; ++k) put(&f[k], 4);
  }
  return s;
}

}  // namespace

TEST_CASE("every LM-O model loads with its normals and colours", "[mesh]") {
  REQUIRE_SHARED_DATA();
  const nlohmann::json info = read_json(test::lmo_dir() + "/models/models_info.json");
  for (int id : kLmoObjects) {
    INFO("object " << id);
    const Mesh mesh = load_mesh(lmo_model("models", id));
    CHECK(mesh.vertices.size() > 1000);
    CHECK(mesh.normals.size() == mesh.vertices.size());
    REQUIRE(mesh.colors.size() == mesh.vertices.size());
    CHECK(mesh.faces.size() > 1000);
    for (const Eigen::Vector3f& c : mesh.colors) REQUIRE((c.minCoeff() >= 0 && c.maxCoeff() <= 1));
    for (const Eigen::Vector3f& n : mesh.normals) REQUIRE(n.norm() == Approx(1).margin(1e-4));
    const BoundingBox box = bounding_box(mesh.vertices);
    const auto& o = info[std::to_string(id)];
    CHECK(box.min.x() == Approx(o["min_x"].get<double>()).margin(1e-3));
    CHECK(box.size().z() == Approx(o["size_z"].get<double>()).margin(1e-3));
  }
  // Exact counts of the first model's header (element vertex 5841, element face 11678).
  const Mesh ape = load_mesh(lmo_model("models", 1));
  CHECK(ape.vertices.size() == 5841);
  CHECK(ape.faces.size() == 11678);
}

TEST_CASE("binary LM-O eval models load and their diameters match models_info.json", "[mesh]") {
  REQUIRE_SHARED_DATA();
  const nlohmann::json info = read_json(test::lmo_dir() + "/models_eval/models_info.json");
  for (int id : kLmoObjects) {
    INFO("object " << id);
    const Mesh mesh = load_mesh(lmo_model("models_eval", id));
    CHECK(mesh.colors.empty());
    const double expected = info[std::to_string(id)]["diameter"].get<double>();
    CHECK(diameter(mesh.vertices) == Approx(expected).epsilon(1e-3));
  }
}

TEST_CASE("a truncated or corrupt PLY fails with an error naming the file", "[mesh]") {
  const fs::path dir = test::temp_dir("ply_bad");
  SECTION("truncated binary body") {
    const std::string ply = binary_tetrahedron(false);
    const fs::path path = dir / "truncated.ply";
    write_text(path, ply.substr(0, ply.size() - 7));
    CHECK_THROWS_WITH(load_mesh(path.string()), Catch::Contains(path.string()) && Catch::Contains("truncated"));
  }
  SECTION("truncated real model") {
    REQUIRE_SHARED_DATA();
    const std::string ply = read_bytes(lmo_model("models_eval", 1));
    const fs::path path = dir / "half.ply";
    write_text(path, ply.substr(0, ply.size() / 2));
    CHECK_THROWS_WITH(load_mesh(path.string()), Catch::Contains(path.string()) && Catch::Contains("face"));
  }
  SECTION("a word where a number belongs names the line and property") {
    const fs::path path = dir / "word.ply";
    write_text(path,
               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
               "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 oops 0\n0 1 0\n3 0 1 2\n");
    CHECK_THROWS_WITH(load_mesh(path.string()),
                      Catch::Contains(path.string()) && Catch::Contains("line 11") && Catch::Contains("'y'"));
  }
  SECTION("a face index out of range") {
    const fs::path path = dir / "index.ply";
    write_text(path,
               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
               "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
    CHECK_THROWS_WITH(load_mesh(path.string()), Catch::Contains("face 0 refers to vertex 7"));
  }
  SECTION("not a PLY at all") {
    const fs::path path = dir / "junk.ply";
    write_text(path, "solid cube\n");
    CHECK_THROWS_WITH(load_mesh(path.string()), Catch::Contains(path.string()) && Catch::Contains("not a PLY"));
  }
  fs::remove_all(dir);
}

TEST_CASE("binary PLY reads the same in both byte orders", "[mesh]") {
  const fs::path dir = test::temp_dir("ply_endian");
  write_text(dir / "le.ply", binary_tetrahedron(false));
  write_text(dir / "be.ply", binary_tetrahedron(true));
  const Mesh le = load_mesh((dir / "le.ply").string()), be = load_mesh((dir / "be.ply").string());
  REQUIRE(le.vertices.size() == 4);
  REQUIRE(be.vertices.size() == 4);
  for (int i = 0; i < 4; ++i) {
    CHECK(le.vertices[i] == be.vertices[i]);
    CHECK(le.colors[i] == be.colors[i]);
    CHECK(le.faces[i] == be.faces[i]);
  }
  CHECK(le.vertices[3] == Eigen::Vector3f(0, 0, 10));
  CHECK(le.colors[2].y() == Approx(102 / 255.f));
  // No normals in the file: they come from the faces and point outwards.
  CHECK(le.normals[3].dot(Eigen::Vector3f(1, 1, 1).normalized()) > 0.5f);
  fs::remove_all(dir);
}

TEST_CASE("PLY quads are triangulated and texture coordinates load with the TextureFile", "[mesh]") {
  const fs::path dir = test::temp_dir("ply_tex");
  cv::imwrite((dir / "skin.png").string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(10, 20, 30)));
  write_text(
      dir / "quad.ply",
      "ply\nformat ascii 1.0\ncomment TextureFile skin.png\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nproperty float texture_u\nproperty float texture_v\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n0 0 0 0 0\n1 0 0 1 0\n1 1 0 1 1\n0 1 0 0 1\n4 0 1 2 3\n");
  const Mesh mesh = load_mesh((dir / "quad.ply").string());
  CHECK(mesh.faces.size() == 2);
  REQUIRE(mesh.has_texture());
  CHECK(mesh.uvs[2] == Eigen::Vector2f(1, 1));
  CHECK(mesh.texture.at<cv::Vec3b>(0, 0) == cv::Vec3b(10, 20, 30));
  CHECK(mesh.normals[0].isApprox(Eigen::Vector3f(0, 0, 1)));
  fs::remove(dir / "skin.png");
  CHECK_THROWS_WITH(load_mesh((dir / "quad.ply").string()), Catch::Contains("skin.png"));
  fs::remove_all(dir);
}

TEST_CASE("per-face PLY texcoords give every corner its own vertex", "[mesh]") {
  const fs::path dir = test::temp_dir("ply_facetex");
  cv::imwrite((dir / "skin.png").string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  write_text(
      dir / "quad.ply",
      "ply\nformat ascii 1.0\ncomment TextureFile skin.png\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 2\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\n"
      "end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 6 0 0 1 0 1 1\n3 0 2 3 6 0 0 0.9 0.9 0 1\n");
  const Mesh mesh = load_mesh((dir / "quad.ply").string());
  REQUIRE(mesh.vertices.size() == 6);
  REQUIRE(mesh.has_texture());
  CHECK(mesh.vertices[mesh.faces[1][1]] == Eigen::Vector3f(1, 1, 0));
  CHECK(mesh.uvs[mesh.faces[1][1]] == Eigen::Vector2f(0.9f, 0.9f));  // the same vertex, another uv in this face
  CHECK(mesh.uvs[mesh.faces[0][2]] == Eigen::Vector2f(1, 1));
  fs::remove_all(dir);
}

TEST_CASE("OBJ loads through assimp and glTF through tinygltf", "[mesh]") {
  const fs::path dir = test::temp_dir("mesh_formats");
  write_text(dir / "square.obj", "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nf 1 2 3 4\n");
  const Mesh obj = load_mesh((dir / "square.obj").string());
  CHECK(obj.vertices.size() == 4);
  CHECK(obj.faces.size() == 2);
  CHECK(bounding_box(obj.vertices).size().isApprox(Eigen::Vector3d(2, 2, 0)));

  // One triangle, translated by a node, with a red base colour.
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const uint16_t ids[4] = {0, 1, 2, 0};
  std::ofstream bin(dir / "tri.bin", std::ios::binary);
  bin.write(reinterpret_cast<const char*>(xyz), sizeof xyz).write(reinterpret_cast<const char*>(ids), sizeof ids);
  bin.close();
  write_text(dir / "tri.gltf", R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0, "translation": [0, 0, 5]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
    "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1]}}],
    "buffers": [{"uri": "tri.bin", "byteLength": 44}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                  {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]})");
  const Mesh gltf = load_mesh((dir / "tri.gltf").string());
  REQUIRE(gltf.vertices.size() == 3);
  CHECK(gltf.vertices[1] == Eigen::Vector3f(1, 0, 5));
  CHECK(gltf.faces[0] == Eigen::Vector3i(0, 1, 2));
  CHECK(gltf.colors[0] == Eigen::Vector3f(1, 0, 0));
  CHECK(gltf.normals[0].isApprox(Eigen::Vector3f(0, 0, 1)));
  CHECK_THROWS_WITH(load_mesh((dir / "missing.obj").string()), Catch::Contains("missing.obj"));

  // The same triangle textured: glTF's v = 0 is the image top, Mesh's the bottom.
  const float uv[6] = {0.25f, 0.1f, 1, 0, 0, 1};
  std::ofstream textured_bin(dir / "textured.bin", std::ios::binary);
  textured_bin.write(reinterpret_cast<const char*>(xyz), sizeof xyz)
      .write(reinterpret_cast<const char*>(uv), sizeof uv);
  textured_bin.write(reinterpret_cast<const char*>(ids), sizeof ids);
  textured_bin.close();
  cv::Mat skin(2, 2, CV_8UC3, cv::Scalar(200, 100, 50));
  skin.at<cv::Vec3b>(0, 0) = cv::Vec3b(1, 2, 3);
  cv::imwrite((dir / "skin.png").string(), skin);
  write_text(dir / "textured.gltf", R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
    "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
    "textures": [{"source": 0}], "images": [{"uri": "skin.png"}],
    "buffers": [{"uri": "textured.bin", "byteLength": 68}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24},
                    {"buffer": 0, "byteOffset": 60, "byteLength": 6}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                  {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"},
                  {"bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR"}]})");
  const Mesh textured = load_mesh((dir / "textured.gltf").string());
  REQUIRE(textured.has_texture());
  CHECK(textured.uvs[0].isApprox(Eigen::Vector2f(0.25f, 0.9f)));
  CHECK(textured.texture.at<cv::Vec3b>(0, 0) == cv::Vec3b(1, 2, 3));
  CHECK(textured.texture.at<cv::Vec3b>(1, 1) == cv::Vec3b(200, 100, 50));
  fs::remove_all(dir);
}

TEST_CASE("the bounding sphere is minimal and the diameter is the exact pair maximum", "[mesh]") {
  std::vector<Eigen::Vector3f> corners;
  for (int i = 0; i < 8; ++i) corners.emplace_back(i & 1 ? 1.f : -1.f, i & 2 ? 1.f : -1.f, i & 4 ? 3.f : 1.f);
  const BoundingSphere cube = bounding_sphere(corners);
  CHECK(cube.center.isApprox(Eigen::Vector3d(0, 0, 2), 1e-9));
  CHECK(cube.radius == Approx(std::sqrt(3.0)));

  std::mt19937 rng(7);
  std::normal_distribution<float> gauss(0.f, 1.f);
  std::vector<Eigen::Vector3f> blob;
  for (int i = 0; i < 2000; ++i) {  // one draw per statement: argument order is unspecified (gcc and clang differ)
    const float x = 3 * gauss(rng), y = gauss(rng), z = 0.5f * gauss(rng);
    blob.emplace_back(x, y, z);
  }
  const BoundingSphere s = bounding_sphere(blob);
  int on_boundary = 0;
  for (const Eigen::Vector3f& p : blob) {
    const double d = (p.cast<double>() - s.center).norm();
    REQUIRE(d <= s.radius * (1 + 1e-9));
    on_boundary += d > s.radius * (1 - 1e-9);
  }
  CHECK(on_boundary >= 2);  // a minimal sphere touches at least two points
  double brute = 0;
  for (size_t i = 0; i < blob.size(); ++i)
    for (size_t j = i + 1; j < blob.size(); ++j)
      brute = std::max(brute, (blob[i].cast<double>() - blob[j].cast<double>()).norm());
  CHECK(diameter(blob) == Approx(brute).epsilon(1e-12));  // differences in double: a float one rounds by 6e-8
}

TEST_CASE("surface samples are area-weighted, on the surface and reproducible", "[mesh]") {
  Mesh mesh;  // two triangles in z = 0 with areas 0.5 and 1.5
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {4, 0, 0}, {4, 1, 0}, {7, 0, 0}};
  mesh.faces = {{0, 1, 2}, {3, 4, 5}};  // the second is wound clockwise; its vertex normals still say +z
  mesh.normals.assign(6, Eigen::Vector3f(0, 0, 1));
  mesh.colors = {{1, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  const SurfaceSamples s = sample_surface(mesh, 20000, 3);
  const long first = std::count(s.faces.begin(), s.faces.end(), 0);
  CHECK(first / 20000.0 == Approx(0.25).margin(0.015));
  for (size_t i = 0; i < s.points.size(); ++i) {
    REQUIRE(s.points[i].z() == 0);
    REQUIRE(s.normals[i].isApprox(Eigen::Vector3f(0, 0, 1)));
    if (s.faces[i] == 0) REQUIRE((s.points[i].x() + s.points[i].y() <= 1 + 1e-6f && s.colors[i].x() > 0.9999f));
  }
  const SurfaceSamples again = sample_surface(mesh, 20000, 3);
  CHECK(again.points == s.points);
  CHECK(sample_surface(mesh, 10, 4).points != sample_surface(mesh, 10, 3).points);
}

TEST_CASE("farthest-point subsampling spreads the points", "[mesh]") {
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i <= 100; ++i) line.emplace_back(static_cast<float>(i), 0.f, 0.f);
  std::vector<int> picked = farthest_point_subsample(line, 3);
  std::sort(picked.begin(), picked.end());
  CHECK(picked == std::vector<int>{0, 50, 100});
  CHECK(farthest_point_subsample(line, 500).size() == line.size());
}
