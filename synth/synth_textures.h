#pragma once
// Random procedural textures for domain randomisation: the image background, the ground plane and the
// distractor shapes of `rag6d synth` get a different one each, so a network cannot learn the context.
#include <opencv2/core.hpp>

#include "core/random.h"

namespace rag6d {

enum class TextureKind { Noise, Stripes, Checkers, Gradient, Shapes };
constexpr int kTextureKinds = 5;

// A CV_8UC3 (BGR) texture of the given kind in random colours:
// - Noise: multi-octave value noise mapped onto a random colour ramp.
// - Stripes: parallel bands at a random angle and period, hard or sinusoidal.
// - Checkers: a rotated checkerboard of random cell size.
// - Gradient: linear or radial, between two colours.
// - Shapes: random filled and outlined circles, rectangles, polygons and lines on a random base.
cv::Mat procedural_texture(TextureKind kind, int width, int height, Generator& rng);

// A texture of a random kind, with mild pixel noise on top (sensor-like grain).
cv::Mat random_texture(int width, int height, Generator& rng);

// A random saturated or pastel colour, BGR in [0, 255].
cv::Scalar random_colour(Generator& rng);

}  // namespace rag6d
