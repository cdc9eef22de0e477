#pragma once
// Everything `rag6d synth` renders besides the per-image choices: the annotated object models, and
// pools of textured distractor shapes and ground planes drawn once from the dataset seed. The assets
// are read-only and shared by all worker threads, so every thread renders the same scene for a seed.
#include <cstdint>
#include <string>
#include <vector>

#include "render/mesh.h"
#include "synth/synth_layout.h"

namespace rag6d {

struct SynthAssets {
  std::vector<int> obj_ids;   // BOP object ids, ascending
  std::vector<Mesh> objects;  // in obj_ids order
  std::vector<Placeable> object_shapes;
  double typical_diameter = 0;  // median object diameter (mm): sets the camera distance

  std::vector<Mesh> distractors;  // boxes, spheres, cylinders, 0.3 to 1 times typical_diameter
  std::vector<Placeable> distractor_shapes;
  std::vector<Mesh> planes;  // ground planes with different textures
};

struct SynthAssetOptions {
  int distractor_pool = 24;
  int plane_pool = 12;
  int texture_size = 512;  // of the ground planes
};

// Loads every object of a BOP models folder (the ids of models_info.json when present, else every
// obj_XXXXXX.ply) and draws the pools from `seed`. Throws naming the folder or file at fault.
SynthAssets load_synth_assets(const std::string& models_dir, uint64_t seed, const SynthAssetOptions& options = {});

}  // namespace rag6d
