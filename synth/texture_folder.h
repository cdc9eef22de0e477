#pragma once
// Photographs and texture images for `rag6d synth --textures DIR` (scripts/install-textures.sh makes
// such a folder from Debian packages): read once, shrunk for the renderer, shared by all threads.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace rag6d {

// Every .jpg, .jpeg and .png directly in `dir`, in name order, as CV_8UC3 (BGR) with the longest side
// at most `max_side` pixels. Throws std::runtime_error naming the path when the folder is missing,
// holds no image, or an image cannot be decoded.
std::vector<cv::Mat> load_texture_folder(const std::string& dir, int max_side);

}  // namespace rag6d
