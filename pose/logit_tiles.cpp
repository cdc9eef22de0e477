#include "pose/logit_tiles.h"

#include <algorithm>
#include <stdexcept>

#include "core/gemm.h"
#include "core/parallel.h"

namespace rag6d {

void for_each_logit_tile(const RowMatrixXf& queries, const std::vector<int>& pixels, const RowMatrixXf& keys,
                         float scale, int key_chunk, const std::function<void(const LogitTile&)>& visit) {
  if (key_chunk < 1) throw std::invalid_argument("key chunk must be >= 1");
  constexpr int kBlockRows = 128;
  const int n = static_cast<int>(pixels.size());
  const int m = static_cast<int>(keys.rows());
  const int blocks = (n + kBlockRows - 1) / kBlockRows;
  parallel_chunks(blocks, blocks, [&](int64_t, int64_t b, int64_t) {  // one block per chunk
    const int first_row = static_cast<int>(b) * kBlockRows;
    const int rows = std::min(kBlockRows, n - first_row);
    RowMatrixXf block(rows, queries.cols());
    for (int i = 0; i < rows; ++i) block.row(i) = scale * queries.row(pixels[first_row + i]);
    RowMatrixXf logits(rows, std::min(key_chunk, m));
    for (int k0 = 0; k0 < m; k0 += key_chunk) {
      const int cols = std::min(key_chunk, m - k0);
      logits.resize(rows, cols);
      // The engine's GEMM (single-threaded inside this chunk), not Eigen's: 2-3x the throughput.
      gemm<float>(false, true, rows, cols, queries.cols(), 1.0f, block.data(), queries.cols(), keys.row(k0).data(),
                  keys.cols(), 0.0f, logits.data(), cols);
      visit(LogitTile{first_row, k0, logits});
    }
  });
}

}  // namespace rag6d
