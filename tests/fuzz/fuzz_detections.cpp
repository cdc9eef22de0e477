// bop/bop_detections and bop/coco_rle: a BOP-22/23 detections JSON with RLE segmentations.
#include <cstdlib>

#include "bop/bop_detections.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return rag6d::fuzz::parse_input(data, size, "detections.json", [](const std::string& path) {
    for (const rag6d::bop::Detection& d : rag6d::bop::read_detections(path)) {
      if (!d.segmentation) continue;
      const rag6d::bop::Rle& rle = *d.segmentation;
      // Decoding allocates height x width: only for masks of a plausible image size.
      if (static_cast<uint64_t>(rle.height) * static_cast<uint64_t>(rle.width) > (1u << 22)) continue;
      const cv::Mat mask = rag6d::bop::rle_decode(rle);
      if (mask.rows != rle.height || mask.cols != rle.width) std::abort();
      // Re-encoding gives the same string form as encoding the canonical counts.
      if (rag6d::bop::rle_counts_from_string(rag6d::bop::rle_counts_to_string(rle.counts)) != rle.counts) std::abort();
    }
  });
}
