#pragma once
// Test objects whose knowledge-base features are known: a cube with a flat colour per face and a ViT
// whose patch feature is LayerNorm(mean colour of the patch).
#include <array>
#include <memory>

#include "nn/vit.h"
#include "render/mesh.h"

namespace rag6d::test {

// A 60 mm cube with one flat colour per face (in the order -x, +x, -y, +y, -z, +z; 24 vertices, so
// colours do not blend at edges).
inline Mesh coloured_cube(const std::array<Eigen::Vector3f, 6>& colours = {Eigen::Vector3f(1, 0, 0), {0, 1, 0},
                                                                   {0, 0, 1}, {1, 1, 0}, {0, 1, 1}, {1, 0, 1}}) {
  Mesh m;
  int face = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      const int base = static_cast<int>(m.vertices.size());
      for (auto [s, t] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        Eigen::Vector3f v;
        v[axis] = 30.0f * sign;
        v[a] = 30.0f * s;
        v[b] = 30.0f * t;
        m.vertices.push_back(v);
        m.colors.push_back(colours[face]);
        m.normals.push_back(Eigen::Vector3f::Unit(axis) * static_cast<float>(sign));
      }
      Eigen::Vector3i f0(base, base + 1, base + 2), f1(base, base + 2, base + 3);
      if (sign < 0) {
        std::swap(f0[1], f0[2]);
        std::swap(f1[1], f1[2]);
      }
      m.faces.push_back(f0);
      m.faces.push_back(f1);
      ++face;
    }
  return m;
}

// A ViT without blocks whose patch token is the patch's mean (normalised) colour, so its
// "features" are LayerNorm(colour): each face of the cube has its own feature.
inline std::shared_ptr<nn::VisionTransformer> colour_vit(int patch) {
  nn::VitOptions o = nn::VitOptions::dinov2(3, 0, 1);
  o.patch = patch;
  o.img_size = 37 * patch;
  auto vit = std::make_shared<nn::VisionTransformer>(o);
  for (auto& slot : vit->named_slots()) {
    Tensor& t = *slot.tensor;
    if (slot.name == "patch_embed.proj.weight") {
      t.fill_(0);
      for (int c = 0; c < 3; ++c) t.select(0, c).select(0, c).fill_(1.0 / (patch * patch));
    } else if (slot.name == "norm.weight") {
      t.fill_(1);
    } else {
      t.fill_(0);
    }
  }
  vit->eval();
  return vit;
}
}  // namespace rag6d::test
