#include "train/run_model.h"

#include "models/encoders.h"
#include "train/knowledge_bases.h"

namespace rag6d {

RunModel build_run_model(const LoadedConfig& c) {
  RunModel run;
  const ModelConfig& m = c.config.model;
  std::shared_ptr<nn::VisionTransformer> vit;
  if (m.variant == "rag6d") {
    vit = make_vit(m.vit, c.base_dir);
    run.knowledge = load_run_knowledge_bases(c, weights_fingerprint(*vit), m.vit.embed_dim);
  } else {
    for (int id : run_object_ids(c)) run.knowledge[id].obj_id = id;
  }
  run.model = std::make_shared<Rag6dModel>(m, c.config.kb, run.knowledge, c.base_dir, vit);
  return run;
}

}  // namespace rag6d
