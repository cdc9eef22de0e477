#include "synth/synth_lighting.h"

#include <algorithm>
#include <cmath>

namespace rag6d {

namespace {

// Tanner Helland's fit of the black-body colour (sRGB, 0..255 per channel) to 100 K steps.
Eigen::Vector3d black_body_rgb(double kelvin) {
  const double t = std::clamp(kelvin, 1000.0, 40000.0) / 100;
  const double r = t <= 66 ? 255 : 329.698727446 * std::pow(t - 60, -0.1332047592);
  const double g = t <= 66 ? 99.4708025861 * std::log(t) - 161.1195681661 : 288.1221695283 * std::pow(t - 60, -0.0755148492);
  const double b = t >= 66 ? 255 : t <= 19 ? 0 : 138.5177312231 * std::log(t - 10) - 305.0447927307;
  return Eigen::Vector3d(r, g, b).cwiseMax(0.0).cwiseMin(255.0);
}

}  // namespace

cv::Scalar colour_temperature(double kelvin) {
  const Eigen::Vector3d c = black_body_rgb(kelvin).cwiseQuotient(black_body_rgb(6500));
  return cv::Scalar(c.z(), c.y(), c.x());
}

SceneLighting random_lighting(const Pose& world_to_camera, double scene_distance, Generator& rng,
                              const LightingOptions& options) {
  SceneLighting scene;
  Lighting& lighting = scene.lighting;
  lighting.phong = true;
  lighting.ambient = rng.uniform(options.ambient_min, options.ambient_max);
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
  const cv::Scalar illuminant = colour_temperature(rng.uniform(options.temperature_min_k, options.temperature_max_k));
  const double brightest = std::max({illuminant[0], illuminant[1], illuminant[2]});
  scene.gain = illuminant * (rng.uniform(options.exposure_min, options.exposure_max) / brightest);
  return scene;
}

}  // namespace rag6d
