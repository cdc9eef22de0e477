// rag6d objects: writes the built-in procedural CAD set (synth/builtin_objects.h) in BOP layout.
#include <cstdio>
#include <filesystem>

#include "apps/commands.h"
#include "synth/builtin_models_folder.h"

namespace rag6d::cli {

namespace {

int run_objects(const Args& args) {
  const std::string models = (std::filesystem::path(args.get("out")) / "models").string();
  const int resolution = args.get_int("resolution");
  if (resolution < 4 || resolution > 400) throw UsageError("--resolution must be in 4..400");
  const BuiltinModelsFolder folder = write_builtin_models(models, resolution);
  for (const BuiltinObject& obj : folder.objects)
    std::printf("  obj %d  %-8s %6zu vertices  diameter %.1f mm\n", obj.id, obj.name.c_str(), obj.mesh.vertices.size(),
                folder.info.at(obj.id).diameter);
  std::printf("wrote %zu objects to %s\n", folder.info.size(), models.c_str());
  return 0;
}

}  // namespace

const Command cmd_objects{
    "objects",
    "Write the built-in procedural CAD objects in BOP layout.\n"
    "Asymmetric, vertex-coloured, 50-250 mm: OUT/models/obj_XXXXXX.ply and OUT/models/models_info.json.",
    {{"out", "DIR", "output dataset folder", "", true},
     {"resolution", "N", "grid cells per cube face of each surface (vertices ~ 6 N^2)", "40"}},
    run_objects};

}  // namespace rag6d::cli
