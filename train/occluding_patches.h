#pragma once
// Occluders pasted into a training crop (SurfEmb's coarse dropout, with textures instead of only flat
// holes): rectangles or ellipses filled with a flat colour, colour noise, a smooth random texture or a
// flipped copy of another part of the crop, so that the network learns to tell the object from things
// in front of it that look like a real scene.
#include <opencv2/core.hpp>

#include "core/random.h"

namespace rag6d {

// Pastes 1..max_patches patches with sides up to max_size x the crop side into a CV_32FC3 crop; returns
// the CV_8U mask (255) of the covered pixels.
cv::Mat paste_occluding_patches(cv::Mat& rgb, int max_patches, double max_size, Generator& rng);

}  // namespace rag6d
