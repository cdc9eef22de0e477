#pragma once
// The built-in objects written as a BOP models folder (what `rag6d objects` does; tests and benchmarks
// use it for models that need no download).
#include <string>
#include <vector>

#include "bop/bop_models_info.h"
#include "synth/builtin_objects.h"

namespace rag6d {

struct BuiltinModelsFolder {
  std::vector<BuiltinObject> objects;
  bop::ModelsInfo info;
};

// Writes models_dir/obj_{id:06d}.ply for every built-in object and models_dir/models_info.json, the
// latter last: a folder with it is complete. Creates the folder; throws naming it when impossible.
BuiltinModelsFolder write_builtin_models(const std::string& models_dir, int resolution = 40);

}  // namespace rag6d
