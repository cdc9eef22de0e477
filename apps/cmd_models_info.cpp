// rag6d models-info: models_info.json for a folder of the user's own CAD models (obj_XXXXXX.ply, mm).
#include <cstdio>
#include <filesystem>

#include "apps/commands.h"
#include "bop/bop_models_info.h"

namespace rag6d::cli {

namespace {

int run_models_info(const Args& args) {
  const std::string models = args.get("models");
  const std::string path = (std::filesystem::path(models) / "models_info.json").string();
  // Symmetries are annotated by hand (as the BOP toolkit's); an existing file keeps them.
  const bop::ModelsInfo known = std::filesystem::exists(path) ? bop::read_models_info(path) : bop::ModelsInfo{};
  const bop::ModelsInfo info = bop::compute_models_info(models, known);
  if (info.empty()) throw std::runtime_error(models + ": no obj_XXXXXX.ply models in the folder");
  bop::write_models_info(path, info);
  for (const auto& [id, m] : info)
    std::printf("  obj %d  diameter %.1f mm  size %.1f x %.1f x %.1f mm  %zu discrete, %zu continuous symmetries\n", id,
                m.diameter, m.size.x(), m.size.y(), m.size.z(), m.symmetries.discrete.size(),
                m.symmetries.continuous.size());
  std::printf("wrote %s\n", path.c_str());
  return 0;
}

}  // namespace

const Command cmd_models_info{
    "models-info",
    "Write models_info.json (diameter, bounding box) for a folder of CAD models in BOP layout.\n"
    "MODELS holds obj_XXXXXX.ply files in millimetres. Diameters are the exact largest vertex distance, as\n"
    "the BOP toolkit computes them. Symmetries cannot be computed: add them by hand to the file; rerunning\n"
    "keeps the symmetries it already lists.",
    {{"models", "DIR", "models folder (obj_XXXXXX.ply)", "", true}},
    run_models_info};

}  // namespace rag6d::cli
