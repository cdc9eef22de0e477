#include "synth/synth_assets.h"

#include <algorithm>
#include <filesystem>

#include "bop/bop_dataset.h"
#include "bop/bop_models_info.h"
#include "core/input_file.h"
#include "synth/synth_distractors.h"
#include "synth/synth_textures.h"
#include "synth/texture_folder.h"

namespace rag6d {

namespace {

constexpr uint64_t kAssetStream = 0xa55e7500d5eedULL;  // keeps the pools independent of the image streams

constexpr double kRoomSides = 40;  // floor side in typical diameters: fills the view at any elevation
const float kFloorTiles[] = {1, 2, 4, 8};

bop::ModelsInfo models_info_of(const std::string& models_dir) {
  const std::string path = models_dir + "/models_info.json";
  return std::filesystem::exists(path) ? bop::read_models_info(path) : bop::compute_models_info(models_dir);
}

// The meshes of a models folder, each (with its object id) in the order of models_info.json.
std::vector<std::pair<int, Mesh>> load_models(const std::string& models_dir, std::vector<double>* diameters) {
  check_input_folder(models_dir, "the models folder");
  std::vector<std::pair<int, Mesh>> models;
  for (const auto& [obj_id, info] : models_info_of(models_dir)) {
    const std::string path = models_dir + "/obj_" + bop::six_digits(obj_id) + ".ply";
    if (!std::filesystem::exists(path))
      throw std::runtime_error(models_dir + "/models_info.json lists object " + std::to_string(obj_id) + " but " +
                               path + " does not exist");
    models.emplace_back(obj_id, load_mesh(path));
    if (diameters) diameters->push_back(info.diameter);
  }
  return models;
}

// The mesh scaled about its bounding sphere's centre so that the sphere's diameter is `size_mm`.
Mesh scaled_to(Mesh mesh, double size_mm) {
  const BoundingSphere sphere = bounding_sphere(mesh.vertices);
  const float scale = static_cast<float>(size_mm / (2 * sphere.radius));
  for (Eigen::Vector3f& v : mesh.vertices) v = (v - sphere.center.cast<float>()) * scale;
  return mesh;
}

}  // namespace

SynthAssets load_synth_assets(const std::string& models_dir, uint64_t seed, const SynthAssetOptions& options) {
  SynthAssets a;
  // first what can fail on bad input, before anything is drawn
  std::vector<double> diameters;
  for (auto& [obj_id, mesh] : load_models(models_dir, &diameters)) {
    a.obj_ids.push_back(obj_id);
    a.objects.push_back(std::move(mesh));
    a.object_shapes.push_back(make_placeable(a.objects.back()));
    double& d = diameters[a.objects.size() - 1];
    if (d <= 0) d = 2 * a.object_shapes.back().sphere.radius;
  }
  std::vector<std::pair<int, Mesh>> distractor_models;
  if (!options.distractor_models_dir.empty()) distractor_models = load_models(options.distractor_models_dir, nullptr);
  if (!options.textures_dir.empty()) {
    a.surface_textures = load_texture_folder(options.textures_dir, options.texture_size);
    a.photographs = true;
  }
  std::nth_element(diameters.begin(), diameters.begin() + diameters.size() / 2, diameters.end());
  a.typical_diameter = diameters[diameters.size() / 2];

  Generator rng(seed ^ kAssetStream);
  for (int i = 0; i < options.distractor_pool; ++i) {
    a.distractors.push_back(random_distractor(static_cast<float>(rng.uniform(0.3, 1.0) * a.typical_diameter), rng));
    a.distractor_shapes.push_back(make_placeable(a.distractors.back()));
  }
  a.primitive_distractors = options.distractor_pool;
  for (auto& [obj_id, mesh] : distractor_models) {
    a.distractors.push_back(scaled_to(std::move(mesh), rng.uniform(0.3, 1.2) * a.typical_diameter));
    a.distractor_shapes.push_back(make_placeable(a.distractors.back()));
  }
  const float side = static_cast<float>(std::max(kRoomSides * a.typical_diameter, options.room_side_mm));
  for (float tiles : kFloorTiles) a.floors.push_back(ground_plane(side, cv::Mat(), tiles));
  a.walls = room_walls(side, side / 2, cv::Mat(), 2);
  if (!a.photographs)
    for (int i = 0; i < options.plane_pool; ++i)
      a.surface_textures.push_back(random_texture(options.texture_size, options.texture_size, rng));
  return a;
}

}  // namespace rag6d
