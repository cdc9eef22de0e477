#pragma once
// Random lighting for synthetic images: one to three point lights above the scene, of random tint
// and strength, and random ambient, diffuse and specular weights.
#include "core/random.h"
#include "render/camera.h"
#include "render/renderer.h"

namespace rag6d {

// Lights are placed in the upper half-space of the world (the ground plane's frame, z up), at 0.5 to 2
// times `scene_distance` from the origin, and given to the renderer in camera coordinates.
Lighting random_lighting(const Pose& world_to_camera, double scene_distance, Generator& rng);

}  // namespace rag6d
