#pragma once
// Small knowledge bases and configs for the model tests.
#include <map>

#include "core/ops.h"
#include "core/random.h"
#include "core/strict_json.h"
#include "models/knowledge_base.h"
#include "models/model_config.h"

namespace rag6d::test {

using rag6d::random_knowledge_base;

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
