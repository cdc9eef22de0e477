#pragma once
// COCO run-length encoding of binary masks, as pycocotools (maskApi.c) defines it: the mask is
// read column by column (column-major, "Fortran order"), counts alternate between runs of 0 and 1
// starting with 0 (so the first count may be 0), and the compressed string form stores each count
// (minus the count two places earlier, from the third on) in 5-bit groups, least significant first,
// as characters '0' + group, with bit 0x20 marking that another group follows.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace rag6d::bop {

struct Rle {
  int height = 0, width = 0;     // "size": [height, width]
  std::vector<uint32_t> counts;  // uncompressed run lengths
};

// mask: CV_8U (non-zero = foreground) of any size.
Rle rle_encode(const cv::Mat& mask);
// Back to a CV_8U mask of 0 and 255; throws when the counts do not cover height * width.
cv::Mat rle_decode(const Rle& rle);

std::string rle_counts_to_string(const std::vector<uint32_t>& counts);
// Throws std::runtime_error on a character outside the encoding or a negative count.
std::vector<uint32_t> rle_counts_from_string(const std::string& text);

}  // namespace rag6d::bop
