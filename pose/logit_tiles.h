#pragma once
// The one loop that touches all pixel-key logits q_x . k. Logits are produced tile by tile (a block
// of pixels times a chunk of keys, one GEMM each), so memory stays bounded however many keys there
// are (M ~ 20000 keys at 74 x 74 pixels would be 440 MB at once). Internal to pose/.
#include <functional>
#include <vector>

#include "pose/pose_inputs.h"

namespace rag6d {

struct LogitTile {
  int first_row = 0;  // index into the pixel list of the tile's first row
  int first_key = 0;
  Eigen::Ref<const RowMatrixXf> logits;  // rows x keys of this tile, already multiplied by `scale`
};

// Calls visit(tile) for every tile of scale * queries[pixels] x keys^T. Within one block of pixels the
// key chunks arrive in increasing key order on one thread; blocks run in parallel (OpenMP), so visit
// may only write state that belongs to its own rows.
void for_each_logit_tile(const RowMatrixXf& queries, const std::vector<int>& pixels, const RowMatrixXf& keys,
                         float scale, int key_chunk, const std::function<void(const LogitTile&)>& visit);

}  // namespace rag6d
