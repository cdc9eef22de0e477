#pragma once
// Everything `rag6d synth` renders besides the per-image choices: the annotated object models, pools
// of distractors (textured shapes drawn from the dataset seed, and the meshes of a distractor models
// folder), the room (a floor and four walls) and the surface textures put on it: the photographs of a
// texture folder, or procedural textures drawn from the seed. The assets are read-only and shared by
// all worker threads, so every thread renders the same scene for a seed.
#include <cstdint>
#include <string>
#include <opencv2/core.hpp>
#include <vector>

#include "render/mesh.h"
#include "synth/synth_layout.h"

namespace rag6d {

struct SynthAssets {
  std::vector<int> obj_ids;   // BOP object ids, ascending
  std::vector<Mesh> objects;  // in obj_ids order
  std::vector<Placeable> object_shapes;
  double typical_diameter = 0;  // median object diameter (mm): sets the camera distance

  // boxes, spheres, cylinders (0.3 to 1 times typical_diameter), then the distractor models (scaled
  // to 0.3 to 1.2 times typical_diameter)
  std::vector<Mesh> distractors;
  std::vector<Placeable> distractor_shapes;
  int primitive_distractors = 0;  // the first ones: boxes, spheres, cylinders (they have uvs)

  std::vector<Mesh> floors;  // untextured, with uvs: the same floor with its texture repeated more or less often
  Mesh walls;                // four walls around the floor, facing inwards, untextured with uvs
  std::vector<cv::Mat> surface_textures;  // for the floor, the walls, the backdrop (and the primitive distractors
                                          // when photographs)
  bool photographs = false;  // surface_textures come from a texture folder
};

struct SynthAssetOptions {
  int distractor_pool = 24;
  int plane_pool = 12;        // procedural surface textures when there is no texture folder
  int texture_size = 512;     // procedural textures' side, and the longest side of loaded photographs
  std::string textures_dir;   // a folder of photographs (synth/texture_folder.h); empty: procedural textures
  std::string distractor_models_dir;  // a BOP models folder whose meshes serve as distractors; empty: none
  double room_side_mm = 0;            // at least this floor side (the camera must fit inside the walls)
};

// Loads every object of a BOP models folder (the ids of models_info.json when present, else every
// obj_XXXXXX.ply) and draws the pools from `seed`. Throws naming the folder or file at fault.
SynthAssets load_synth_assets(const std::string& models_dir, uint64_t seed, const SynthAssetOptions& options = {});

}  // namespace rag6d
