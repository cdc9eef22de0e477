// rag6d objects: writes the built-in procedural CAD set (train/builtin_objects.h) in BOP layout.
#include <cstdio>
#include <filesystem>

#include "apps/commands.h"
#include "render/ply_writer.h"
#include "train/bop_models_info.h"
#include "train/builtin_objects.h"

namespace rag6d::cli {

namespace {

int run_objects(const Args& args) {
  namespace fs = std::filesystem;
  const fs::path models = fs::path(args.get("out")) / "models";
  const int resolution = args.get_int("resolution");
  if (resolution < 4 || resolution > 400) throw UsageError("--resolution must be in 4..400");
  std::error_code ec;
  fs::create_directories(models, ec);
  if (ec) throw std::runtime_error(models.string() + ": cannot create folder (" + ec.message() + ")");

  bop::ModelsInfo info;
  for (const BuiltinObject& obj : builtin_objects(resolution)) {
    char name[32];
    std::snprintf(name, sizeof(name), "obj_%06d.ply", obj.id);
    save_ply((models / name).string(), obj.mesh);
    info[obj.id] = bop::compute_model_info(obj.mesh.vertices);
    std::printf("  obj %d  %-8s %6zu vertices  diameter %.1f mm\n", obj.id, obj.name.c_str(), obj.mesh.vertices.size(),
                info[obj.id].diameter);
  }
  // models_info.json last: a folder with it is complete.
  bop::write_models_info((models / "models_info.json").string(), info);
  std::printf("wrote %zu objects to %s\n", info.size(), models.string().c_str());
  return 0;
}

}  // namespace

const Command cmd_objects{
    "objects",
    "Write the built-in procedural CAD objects (asymmetric, vertex-coloured, 50-250 mm) in BOP layout:\n"
    "OUT/models/obj_XXXXXX.ply and OUT/models/models_info.json.",
    {{"out", "DIR", "output dataset folder", "", true},
     {"resolution", "N", "grid cells per cube face of each surface (vertices ~ 6 N^2)", "40"}},
    run_objects};

}  // namespace rag6d::cli
