#include "models/dino_upsample.h"

#include "core/strict_json.h"

namespace rag6d {

DinoUpsampleGeometry dino_upsample_geometry(int patches, int grid, const std::string& where) {
  for (int padding = 0; padding <= 3; ++padding)
    for (int output_padding = 0; output_padding <= 1; ++output_padding)
      if (2 * patches + 1 - 2 * padding + output_padding == grid) return {padding, output_padding};
  throw ConfigError(where + ": no ConvTranspose2d(k=3, s=2) maps the " + std::to_string(patches) + "x" +
                    std::to_string(patches) + " patch grid to the " + std::to_string(grid) + "x" +
                    std::to_string(grid) +
                    " trunk grid (crop/8); choose crop and patch so that crop/8 is between 2P-5 and 2P+2 with "
                    "P = crop/patch");
}

}  // namespace rag6d
