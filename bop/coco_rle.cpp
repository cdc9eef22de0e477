#include "bop/coco_rle.h"

#include <stdexcept>

namespace rag6d::bop {

Rle rle_encode(const cv::Mat& mask) {
  if (mask.type() != CV_8UC1) throw std::invalid_argument("rle_encode: the mask must be single-channel 8-bit");
  Rle rle{mask.rows, mask.cols, {}};
  bool current = false;
  uint32_t run = 0;
  for (int x = 0; x < mask.cols; ++x)
    for (int y = 0; y < mask.rows; ++y) {
      const bool v = mask.at<uint8_t>(y, x) != 0;
      if (v != current) {
        rle.counts.push_back(run);
        run = 0;
        current = v;
      }
      ++run;
    }
  rle.counts.push_back(run);
  return rle;
}

cv::Mat rle_decode(const Rle& rle) {
  if (rle.height < 0 || rle.width < 0) throw std::runtime_error("RLE: negative size");
  uint64_t total = 0;
  for (uint32_t c : rle.counts) total += c;
  const uint64_t expected = static_cast<uint64_t>(rle.height) * static_cast<uint64_t>(rle.width);
  if (total != expected)
    throw std::runtime_error("RLE: the counts cover " + std::to_string(total) + " pixels, the size [" +
                             std::to_string(rle.height) + ", " + std::to_string(rle.width) + "] has " +
                             std::to_string(expected));
  cv::Mat mask(rle.height, rle.width, CV_8UC1, cv::Scalar(0));
  uint64_t index = 0;
  bool value = false;
  for (uint32_t c : rle.counts) {
    for (uint32_t k = 0; k < c; ++k, ++index)
      if (value) mask.at<uint8_t>(static_cast<int>(index % rle.height), static_cast<int>(index / rle.height)) = 255;
    value = !value;
  }
  return mask;
}

std::string rle_counts_to_string(const std::vector<uint32_t>& counts) {
  std::string out;
  for (size_t i = 0; i < counts.size(); ++i) {
    long long x = counts[i];
    if (i > 2) x -= counts[i - 2];  // delta to the run of the same value
    bool more = true;
    while (more) {
      char c = static_cast<char>(x & 0x1f);
      x >>= 5;  // arithmetic shift: negative deltas end at -1
      more = (c & 0x10) ? x != -1 : x != 0;
      if (more) c |= 0x20;
      out.push_back(static_cast<char>(c + 48));
    }
  }
  return out;
}

std::vector<uint32_t> rle_counts_from_string(const std::string& text) {
  std::vector<uint32_t> counts;
  size_t p = 0;
  while (p < text.size()) {
    long long x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= text.size()) throw std::runtime_error("RLE counts string ends inside a number");
      const int c = text[p] - 48;
      if (c < 0 || c > 0x3f || k > 6)
        throw std::runtime_error("RLE counts string: unexpected character '" + std::string(1, text[p]) + "' at " +
                                 std::to_string(p));
      x |= static_cast<long long>(c & 0x1f) << (5 * k);
      more = (c & 0x20) != 0;
      ++p;
      ++k;
      if (!more && (c & 0x10)) x -= 1LL << (5 * k);  // sign-extend the last group
    }
    if (counts.size() > 2) x += counts[counts.size() - 2];
    if (x < 0 || x > UINT32_MAX) throw std::runtime_error("RLE counts string: invalid count at " + std::to_string(p));
    counts.push_back(static_cast<uint32_t>(x));
  }
  return counts;
}

}  // namespace rag6d::bop
