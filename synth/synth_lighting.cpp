#include "synth/synth_lighting.h"

#include <cmath>

namespace rag6d {

Lighting random_lighting(const Pose& world_to_camera, double scene_distance, Generator& rng) {
  Lighting lighting;
  lighting.phong = true;
  lighting.ambient = rng.uniform(0.1, 0.45);
  lighting.diffuse = rng.uniform(0.5, 0.9);
  lighting.specular = rng.uniform(0.0, 0.5);
  lighting.shininess = std::exp(rng.uniform(std::log(4.0), std::log(96.0)));
  lighting.lights.clear();
  const int count = static_cast<int>(rng.randint(1, 4));
  for (int i = 0; i < count; ++i) {
    const double elevation = rng.uniform(0.15, 0.5 * M_PI), azimuth = rng.uniform(0, 2 * M_PI);
    const double distance = rng.uniform(0.5, 2.0) * scene_distance;
    const Eigen::Vector3d world =
        distance * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                                   std::sin(elevation));
    // near-white with a random tint; the strength is split over the lights so the image does not saturate
    const double strength = rng.uniform(0.7, 1.3) / std::sqrt(static_cast<double>(count));
    const Eigen::Vector3d tint(rng.uniform(0.8, 1.0), rng.uniform(0.8, 1.0), rng.uniform(0.8, 1.0));
    lighting.lights.push_back(Light{world_to_camera.apply(world), strength * tint / tint.maxCoeff()});
  }
  return lighting;
}

}  // namespace rag6d
