#pragma once
// Small knowledge bases and configs for the model tests.
#include <map>

#include "core/ops.h"
#include "core/random.h"
#include "models/knowledge_base.h"
#include "core/strict_json.h"
#include "models/model_config.h"

namespace rag6d::test {

// A KB of `points` random surface points on the unit sphere with random features of width `dim`.
inline KnowledgeBase random_knowledge_base(int obj_id, int64_t points, int64_t dim, uint64_t seed) {
  Generator gen(seed);
  KnowledgeBase kb;
  kb.obj_id = obj_id;
  Tensor p = randn({points, 3}, gen);
  kb.points = div(p, sqrt(sum(mul(p, p), {1}, true)));
  kb.normals = kb.points.clone();
  kb.colors = rand({points, 3}, gen);
  kb.features = randn({points, dim}, gen);
  return kb;
}

// The model and kb sections of a shipped config (configs/NAME).
struct ModelSections {
  ModelConfig model;
  KbConfig kb;
};
inline ModelSections load_model_sections(const std::string& name) {
  const std::string path = std::string(RAG6D_SOURCE_DIR) + "/configs/" + name;
  const nlohmann::json j = read_json_file(path);
  return {parse_strict<ModelConfig>(j.value("model", nlohmann::json()), path + ": model"),
          parse_strict<KbConfig>(j.value("kb", nlohmann::json()), path + ": kb")};
}

}  // namespace rag6d::test
