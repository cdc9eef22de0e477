#pragma once
// The learned upsampling of the ViT patch grid to the trunk's crop/8 grid: a ConvTranspose2d with
// kernel 3 and stride 2 whose padding and output_padding are chosen so that P patches per side
// become G cells: G = 2P + 1 - 2 padding + output_padding (PyTorch's output-size formula). The
// paper's 224 crop with patch 14 maps 16 -> 28 with padding 3 and output_padding 1 (SPEC §2).
#include <string>

namespace rag6d {

struct DinoUpsampleGeometry {
  int padding = 0, output_padding = 0;
};

// Throws ConfigError naming `where` when no padding in 0..3 fits.
DinoUpsampleGeometry dino_upsample_geometry(int patches, int grid, const std::string& where);

}  // namespace rag6d
