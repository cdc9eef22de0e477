#pragma once
// Random lighting for synthetic images: one to three point lights above the scene, of random tint
// and strength, random ambient, diffuse and specular weights; and the camera's view of the light as a
// whole: the illuminant's colour temperature and the exposure, applied to the rendered image.
#include <opencv2/core.hpp>

#include "core/random.h"
#include "render/camera.h"
#include "render/renderer.h"

namespace rag6d {

struct LightingOptions {
  double ambient_min = 0.1, ambient_max = 0.45;
  double temperature_min_k = 6500, temperature_max_k = 6500;  // illuminant colour temperature (Kelvin); 6500 = white
  double exposure_min = 1, exposure_max = 1;                  // image brightness factor (< 1: dim)
};

struct SceneLighting {
  Lighting lighting;  // for the renderer
  cv::Scalar gain;    // per BGR channel, multiplies the rendered image: exposure x illuminant colour
};

// Lights are placed in the upper half-space of the world (the ground plane's frame, z up), at 0.5 to 2
// times `scene_distance` from the origin, and given to the renderer in camera coordinates.
SceneLighting random_lighting(const Pose& world_to_camera, double scene_distance, Generator& rng,
                              const LightingOptions& options = {});

// The colour of a black body at `kelvin` (1000-40000), BGR, normalised so that 6500 K is (1, 1, 1).
cv::Scalar colour_temperature(double kelvin);

}  // namespace rag6d
