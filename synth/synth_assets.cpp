#include "synth/synth_assets.h"

#include <algorithm>
#include <filesystem>

#include "bop/bop_dataset.h"
#include "bop/bop_models_info.h"
#include "core/input_file.h"
#include "synth/synth_distractors.h"
#include "synth/synth_textures.h"

namespace rag6d {

namespace {

constexpr uint64_t kAssetStream = 0xa55e7500d5eedULL;  // keeps the pools independent of the image streams

bop::ModelsInfo models_info_of(const std::string& models_dir) {
  const std::string path = models_dir + "/models_info.json";
  return std::filesystem::exists(path) ? bop::read_models_info(path) : bop::compute_models_info(models_dir);
}

}  // namespace

SynthAssets load_synth_assets(const std::string& models_dir, uint64_t seed, const SynthAssetOptions& options) {
  check_input_folder(models_dir, "the models folder");
  SynthAssets a;
  std::vector<double> diameters;
  for (const auto& [obj_id, info] : models_info_of(models_dir)) {
    const std::string path = models_dir + "/obj_" + bop::six_digits(obj_id) + ".ply";
    if (!std::filesystem::exists(path))
      throw std::runtime_error(models_dir + "/models_info.json lists object " + std::to_string(obj_id) + " but " +
                               path + " does not exist");
    a.obj_ids.push_back(obj_id);
    a.objects.push_back(load_mesh(path));
    a.object_shapes.push_back(make_placeable(a.objects.back()));
    diameters.push_back(info.diameter > 0 ? info.diameter : 2 * a.object_shapes.back().sphere.radius);
  }
  std::nth_element(diameters.begin(), diameters.begin() + diameters.size() / 2, diameters.end());
  a.typical_diameter = diameters[diameters.size() / 2];

  Generator rng(seed ^ kAssetStream);
  for (int i = 0; i < options.distractor_pool; ++i) {
    a.distractors.push_back(random_distractor(static_cast<float>(rng.uniform(0.3, 1.0) * a.typical_diameter), rng));
    a.distractor_shapes.push_back(make_placeable(a.distractors.back()));
  }
  // Large enough to fill the view behind the objects at any sampled elevation; the texture repeats so
  // that its detail stays at a plausible scale.
  const float side = static_cast<float>(40 * a.typical_diameter);
  for (int i = 0; i < options.plane_pool; ++i)
    a.planes.push_back(ground_plane(side, random_texture(options.texture_size, options.texture_size, rng),
                                    static_cast<float>(rng.uniform(3, 12))));
  return a;
}

}  // namespace rag6d
