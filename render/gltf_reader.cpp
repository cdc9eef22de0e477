// glTF 2.0 (.gltf and .glb) through tinygltf: triangle primitives of the default scene, merged into one
// mesh with node transforms applied. Colours: COLOR_0, else the material's baseColorFactor. Texture:
// the (single) baseColorTexture. glTF puts v = 0 at the top of the image; Mesh keeps v = 0 at the
// bottom, so v is flipped here.
//
// tinygltf is compiled here from its header: the packaged shared library's object layout does not
// match its installed header (default callbacks read as unset, then a crash in free()). Images are
// decoded by OpenCV instead of the bundled stb_image.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <stdexcept>

#include "render/mesh_readers.h"

namespace rag6d::detail {
namespace {

struct GltfMerge {
  const std::string& path;
  const tinygltf::Model& model;
  Mesh mesh;
  bool any_uvs = false;
  int texture = -1;  // index into model.textures
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

// Reads accessor `index` as floats (components per element = `width`), undoing normalised integers.
std::vector<float> read_accessor(const GltfMerge& m, int index, int width) {
  const tinygltf::Accessor& a = m.model.accessors.at(index);
  if (a.sparse.isSparse) fail(m.path, "sparse accessors are not supported (accessor " + std::to_string(index) + ")");
  if (a.bufferView < 0) fail(m.path, "accessor " + std::to_string(index) + " has no buffer view");
  const int components = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  if (components < width) fail(m.path, "accessor " + std::to_string(index) + " has too few components");
  const tinygltf::BufferView& view = m.model.bufferViews.at(a.bufferView);
  const tinygltf::Buffer& buffer = m.model.buffers.at(view.buffer);
  const int component_size = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  const size_t stride = view.byteStride ? view.byteStride : static_cast<size_t>(components * component_size);
  const size_t start = view.byteOffset + a.byteOffset;
  if (a.count > 0 && start + (a.count - 1) * stride + components * component_size > buffer.data.size())
    fail(m.path, "accessor " + std::to_string(index) + " reads past the end of its buffer");
  std::vector<float> out(a.count * width);
  for (size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = buffer.data.data() + start + i * stride;
    for (int c = 0; c < width; ++c) {
      const unsigned char* q = p + c * component_size;
      float v = 0;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
          std::memcpy(&v, q, 4);
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          v = *q / (a.normalized ? 255.f : 1.f);
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          uint16_t s;
          std::memcpy(&s, q, 2);
          v = s / (a.normalized ? 65535.f : 1.f);
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
          uint32_t u;
          std::memcpy(&u, q, 4);
          v = static_cast<float>(u);
          break;
        }
        default:
          fail(m.path, "accessor " + std::to_string(index) + " has an unsupported component type");
      }
      out[i * width + c] = v;
    }
  }
  return out;
}

int attribute(const tinygltf::Primitive& p, const char* name) {
  const auto it = p.attributes.find(name);
  return it == p.attributes.end() ? -1 : it->second;
}

void append_primitive(GltfMerge& m, const tinygltf::Primitive& p, const Eigen::Matrix4d& transform) {
  if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != -1) return;  // points and lines carry no surface
  const int position = attribute(p, "POSITION");
  if (position < 0) fail(m.path, "a primitive has no POSITION attribute");
  const std::vector<float> xyz = read_accessor(m, position, 3);
  const size_t n = xyz.size() / 3;
  const int normal = attribute(p, "NORMAL"), colour = attribute(p, "COLOR_0"), uv = attribute(p, "TEXCOORD_0");
  const std::vector<float> nrm = normal >= 0 ? read_accessor(m, normal, 3) : std::vector<float>(3 * n, 0.f);
  const std::vector<float> col = colour >= 0 ? read_accessor(m, colour, 3) : std::vector<float>();
  const std::vector<float> tex = uv >= 0 ? read_accessor(m, uv, 2) : std::vector<float>(2 * n, 0.f);
  Eigen::Vector3f base(1, 1, 1);
  if (p.material >= 0) {
    const tinygltf::Material& material = m.model.materials.at(p.material);
    const auto& f = material.pbrMetallicRoughness.baseColorFactor;
    base = Eigen::Vector3d(f[0], f[1], f[2]).cast<float>();
    const int texture = material.pbrMetallicRoughness.baseColorTexture.index;
    if (texture >= 0 && m.texture >= 0 && texture != m.texture)
      fail(m.path, "primitives use different base colour textures; a rag6d mesh carries one texture");
    if (texture >= 0) m.texture = texture;
  }
  const Eigen::Matrix3d linear = transform.topLeftCorner<3, 3>();
  const Eigen::Matrix3d normal_transform = linear.inverse().transpose();
  const int offset = static_cast<int>(m.mesh.vertices.size());
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d x(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    m.mesh.vertices.push_back((linear * x + transform.topRightCorner<3, 1>()).cast<float>());
    m.mesh.normals.push_back(
        (normal_transform * Eigen::Vector3d(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2])).cast<float>());
    m.mesh.colors.push_back(col.empty() ? base : Eigen::Vector3f(col[3 * i], col[3 * i + 1], col[3 * i + 2]));
    m.mesh.uvs.emplace_back(tex[2 * i], 1.f - tex[2 * i + 1]);
  }
  m.any_uvs = m.any_uvs || uv >= 0;
  std::vector<float> ids;
  if (p.indices >= 0) {
    ids = read_accessor(m, p.indices, 1);
  } else {
    for (size_t i = 0; i < n; ++i) ids.push_back(static_cast<float>(i));
  }
  for (size_t k = 0; k + 2 < ids.size(); k += 3) {
    for (int j = 0; j < 3; ++j)
      if (ids[k + j] >= n)
        fail(m.path, "a primitive's index " + std::to_string(ids[k + j]) + " exceeds its vertex count");
    m.mesh.faces.emplace_back(offset + static_cast<int>(ids[k]), offset + static_cast<int>(ids[k + 1]),
                              offset + static_cast<int>(ids[k + 2]));
  }
}

Eigen::Matrix4d node_matrix(const tinygltf::Node& node) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (node.matrix.size() == 16) {
    for (int i = 0; i < 16; ++i) m(i % 4, i / 4) = node.matrix[i];  // column-major in glTF
    return m;
  }
  Eigen::Affine3d a = Eigen::Affine3d::Identity();
  if (node.translation.size() == 3)
    a.translate(Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4)
    a.rotate(Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]));
  if (node.scale.size() == 3) a.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
  return a.matrix();
}

void append_node(GltfMerge& m, int index, const Eigen::Matrix4d& parent, int depth) {
  if (depth > 64) fail(m.path, "the node hierarchy is deeper than 64 (a cycle?)");
  const tinygltf::Node& node = m.model.nodes.at(index);
  const Eigen::Matrix4d transform = parent * node_matrix(node);
  if (node.mesh >= 0)
    for (const tinygltf::Primitive& p : m.model.meshes.at(node.mesh).primitives) append_primitive(m, p, transform);
  for (int child : node.children) append_node(m, child, transform, depth + 1);
}

void load_texture(GltfMerge& m) {
  const tinygltf::Texture& texture = m.model.textures.at(m.texture);
  if (texture.source < 0) fail(m.path, "the base colour texture has no image");
  const tinygltf::Image& image = m.model.images.at(texture.source);
  if (image.image.empty() || image.bits != 8 || (image.component != 3 && image.component != 4))
    fail(m.path, "the base colour image '" + image.uri + "' is not an 8-bit RGB or RGBA image");
  const cv::Mat rgb(image.height, image.width, image.component == 3 ? CV_8UC3 : CV_8UC4,
                    const_cast<unsigned char*>(image.image.data()));
  cv::cvtColor(rgb, m.mesh.texture, image.component == 3 ? cv::COLOR_RGB2BGR : cv::COLOR_RGBA2BGR);
  m.mesh.texture_path = image.uri.empty() ? m.path + "#image" + std::to_string(texture.source) : image.uri;
}

// Image decoding for tinygltf through OpenCV, as 8-bit RGBA.
bool decode_image(tinygltf::Image* image, const int index, std::string* error, std::string*, int, int,
                  const unsigned char* bytes, int size, void*) {
  const cv::Mat bgra = cv::imdecode(cv::Mat(1, size, CV_8U, const_cast<unsigned char*>(bytes)), cv::IMREAD_UNCHANGED);
  if (bgra.empty() || bgra.depth() != CV_8U) {
    if (error) *error += "cannot decode image " + std::to_string(index) + " as an 8-bit image\n";
    return false;
  }
  cv::Mat rgba;
  const int code = bgra.channels() == 1   ? cv::COLOR_GRAY2RGBA
                   : bgra.channels() == 3 ? cv::COLOR_BGR2RGBA
                                          : cv::COLOR_BGRA2RGBA;
  cv::cvtColor(bgra, rgba, code);
  image->width = rgba.cols;
  image->height = rgba.rows;
  image->component = 4;
  image->bits = 8;
  image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  image->image.assign(rgba.data, rgba.data + rgba.total() * 4);
  return true;
}

}  // namespace

Mesh read_gltf(const std::string& path) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&decode_image, nullptr);
  tinygltf::Model model;
  std::string error, warning;
  const bool binary =
      path.size() >= 4 && (path.substr(path.size() - 4) == ".glb" || path.substr(path.size() - 4) == ".GLB");
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &error, &warning, path)
                         : loader.LoadASCIIFromFile(&model, &error, &warning, path);
  if (!ok) fail(path, "cannot read the glTF file (tinygltf: " + error + ")");
  GltfMerge m{path, model, Mesh{}, false, -1};
  const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (model.scenes.empty()) fail(path, "the file has no scene");
  for (int node : model.scenes.at(scene).nodes) append_node(m, node, Eigen::Matrix4d::Identity(), 0);
  if (m.mesh.faces.empty()) fail(path, "the file has no triangles");
  if (!m.any_uvs) m.mesh.uvs.clear();
  if (m.any_uvs && m.texture >= 0) load_texture(m);
  return std::move(m.mesh);
}

}  // namespace rag6d::detail
