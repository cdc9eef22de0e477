#pragma once
// Test targets: which images (and, for BOP19, which objects and how many instances) a method is
// evaluated on. test_targets_bop19.json lists {scene_id, im_id, obj_id, inst_count}; the BOP24-style
// files (test_targets_bop24.json) list images only: {scene_id, im_id}.
#include <string>
#include <vector>

namespace rag6d::bop {

struct TestTarget {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;      // 0 in an image-level (BOP24) target: every annotated object of the image
  int inst_count = 0;  // instances of obj_id to find; 0 in an image-level target
  bool image_level() const { return obj_id == 0; }
};

// Reads either style; a file mixing per-object and image-level entries is an error.
std::vector<TestTarget> read_targets(const std::string& path);
// Writes per-object targets in the BOP19 layout and image-level ones in the BOP24 layout.
void write_targets(const std::string& path, const std::vector<TestTarget>& targets);

}  // namespace rag6d::bop
