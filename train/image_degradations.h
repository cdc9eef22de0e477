#pragma once
// What a real camera does to an image after the light reaches it, as augmentations of a CV_32FC3 RGB
// crop in [0, 1] (train/augment.h draws their parameters): optics (motion blur), sensor (shot noise,
// Bayer mosaic and demosaicking) and on-camera processing (CLAHE, unsharp masking, JPEG). Each works in
// place; the results may leave [0, 1] (augment_crop clamps once at the end).
#include <opencv2/core.hpp>

#include "core/random.h"

namespace rag6d {

// A line kernel `length` pixels long (odd, at least 3) at `angle` radians.
void motion_blur(cv::Mat& rgb, int length, double angle);

// Photon noise: per channel and pixel, normal with std k sqrt(I).
void shot_noise(cv::Mat& rgb, double k, Generator& rng);

// Additive normal noise of std `stddev` per channel and pixel.
void gaussian_noise(cv::Mat& rgb, double stddev, Generator& rng);

// Keeps one channel per pixel in a Bayer pattern of phase 0..3 (where red sits in the 2 x 2 cell), then
// reconstructs the other two by OpenCV's bilinear or edge-aware demosaicking; quantises to 8 bits.
void bayer_demosaic(cv::Mat& rgb, int phase, bool edge_aware);

// Contrast-limited adaptive histogram equalisation of the CIELAB lightness (8-bit, tiles of about
// 28 pixels as on a 224 crop's 8 x 8 grid).
void clahe(cv::Mat& rgb, double clip_limit);

// I + amount (I - G_sigma * I).
void unsharp_mask(cv::Mat& rgb, double sigma, double amount);

// Encodes as a JPEG of `quality` (1..100) and decodes again.
void jpeg_recompress(cv::Mat& rgb, int quality);

}  // namespace rag6d
