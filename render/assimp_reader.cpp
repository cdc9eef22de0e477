// Formats other than PLY and glTF (OBJ, STL, OFF, FBX, DAE, ...) through assimp. All parts are merged
// into one mesh in the root frame; colours come from the vertex colours or, failing that, from the
// material's diffuse colour; the texture is the (single) diffuse texture.
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <stdexcept>

#include "render/mesh_readers.h"

namespace rag6d::detail {
namespace {

struct MergeState {
  const std::string& path;
  const aiScene& scene;
  Mesh mesh;
  bool any_uvs = false;
  std::string texture_name;  // as the material names it
};

Eigen::Vector3f diffuse_colour(const aiMaterial& material) {
  aiColor4D c(1, 1, 1, 1);
  material.Get(AI_MATKEY_COLOR_DIFFUSE, c);
  return {c.r, c.g, c.b};
}

void note_texture(MergeState& state, const aiMaterial& material) {
  aiString name;
  if (material.GetTexture(aiTextureType_DIFFUSE, 0, &name) != AI_SUCCESS) return;
  if (!state.texture_name.empty() && state.texture_name != name.C_Str())
    throw std::runtime_error(state.path + ": parts use different textures ('" + state.texture_name + "' and '" +
                             name.C_Str() + "'); a rag6d mesh carries one texture");
  state.texture_name = name.C_Str();
}

void append_part(MergeState& state, const aiMesh& part, const aiMatrix4x4& transform) {
  const aiMatrix3x3 normal_transform = aiMatrix3x3(transform).Inverse().Transpose();
  const aiMaterial& material = *state.scene.mMaterials[part.mMaterialIndex];
  const Eigen::Vector3f base_colour = diffuse_colour(material);
  note_texture(state, material);
  Mesh& mesh = state.mesh;
  const int offset = static_cast<int>(mesh.vertices.size());
  for (unsigned i = 0; i < part.mNumVertices; ++i) {
    const aiVector3D p = transform * part.mVertices[i];
    mesh.vertices.emplace_back(p.x, p.y, p.z);
    if (part.mNormals) {
      const aiVector3D n = normal_transform * part.mNormals[i];
      mesh.normals.emplace_back(n.x, n.y, n.z);
    } else {
      mesh.normals.emplace_back(0.f, 0.f, 0.f);  // load_mesh then derives all normals from the faces
    }
    if (part.mColors[0])
      mesh.colors.emplace_back(part.mColors[0][i].r, part.mColors[0][i].g, part.mColors[0][i].b);
    else
      mesh.colors.push_back(base_colour);
    if (part.mTextureCoords[0])
      mesh.uvs.emplace_back(part.mTextureCoords[0][i].x, part.mTextureCoords[0][i].y);
    else
      mesh.uvs.emplace_back(0.f, 0.f);
  }
  state.any_uvs = state.any_uvs || part.mTextureCoords[0] != nullptr;
  for (unsigned f = 0; f < part.mNumFaces; ++f) {
    const aiFace& face = part.mFaces[f];
    if (face.mNumIndices != 3) continue;  // points and lines left after triangulation
    mesh.faces.emplace_back(offset + face.mIndices[0], offset + face.mIndices[1], offset + face.mIndices[2]);
  }
}

void append_node(MergeState& state, const aiNode& node, const aiMatrix4x4& parent) {
  const aiMatrix4x4 transform = parent * node.mTransformation;
  for (unsigned i = 0; i < node.mNumMeshes; ++i) append_part(state, *state.scene.mMeshes[node.mMeshes[i]], transform);
  for (unsigned i = 0; i < node.mNumChildren; ++i) append_node(state, *node.mChildren[i], transform);
}

// A texture is a file next to the model or, with a "*N" name, embedded in it.
void load_texture(MergeState& state) {
  if (const aiTexture* embedded = state.scene.GetEmbeddedTexture(state.texture_name.c_str())) {
    if (embedded->mHeight != 0)
      throw std::runtime_error(state.path + ": uncompressed embedded textures are not supported");
    const cv::Mat bytes(1, static_cast<int>(embedded->mWidth), CV_8U, embedded->pcData);
    state.mesh.texture = cv::imdecode(bytes, cv::IMREAD_COLOR);
    state.mesh.texture_path = std::filesystem::absolute(state.path).string() + state.texture_name;
  } else {
    const auto file = std::filesystem::path(state.path).parent_path() / state.texture_name;
    state.mesh.texture = cv::imread(file.string(), cv::IMREAD_COLOR);
    state.mesh.texture_path = std::filesystem::absolute(file).string();
  }
  if (state.mesh.texture.empty())
    throw std::runtime_error(state.path + ": cannot read its texture '" + state.texture_name + "'");
}

}  // namespace

Mesh read_with_assimp(const std::string& path) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE))
    throw std::runtime_error(path + ": cannot read the mesh (assimp: " + importer.GetErrorString() + ")");
  MergeState state{path, *scene, Mesh{}, false, ""};
  append_node(state, *scene->mRootNode, aiMatrix4x4());
  if (state.mesh.faces.empty()) throw std::runtime_error(path + ": the file has no triangles");
  if (!state.any_uvs) state.mesh.uvs.clear();
  if (state.any_uvs && !state.texture_name.empty()) load_texture(state);
  return std::move(state.mesh);
}

}  // namespace rag6d::detail
