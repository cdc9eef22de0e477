#pragma once
// What a real colour camera does to the image the renderer gives: defocus and motion blur, sensor
// noise (shot noise growing with the signal, and read noise), a tone curve (gamma), and the JPEG
// quality it is stored with. Each is drawn per image from a range; a range of zeros turns it off.
#include <opencv2/core.hpp>

#include "core/random.h"

namespace rag6d {

struct CameraModelOptions {
  double defocus_probability = 0.5, defocus_max_px = 1.2;  // Gaussian blur sigma, uniform in [0.3, max]
  double motion_probability = 0.2, motion_max_px = 6;      // a line kernel of uniform length and angle
  double shot_noise_max = 0.3;  // noise variance per unit of intensity (8-bit units), uniform in [0, max]
  double read_noise_max = 3;    // noise sigma (8-bit units), uniform in [0, max]
  double gamma_min = 0.8, gamma_max = 1.25;  // intensity -> 255 (intensity / 255)^gamma
  int jpeg_quality_min = 70, jpeg_quality_max = 95;
};

// Applies blur, noise and the tone curve to `bgr` (CV_8UC3) in place and returns the JPEG quality to
// store it with. Everything random comes from `rng`.
int apply_camera_model(cv::Mat& bgr, Generator& rng, const CameraModelOptions& options = {});

}  // namespace rag6d
