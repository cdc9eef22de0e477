#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "core/safetensors.h"
#include "model_fixtures.h"
#include "models/knowledge_base.h"
#include "test_data.h"

using namespace rag6d;

TEST_CASE("knowledge bases round-trip through safetensors and reject other files") {
  const KnowledgeBase kb = test::random_knowledge_base(12, 20, 8, 3);
  const auto dir = test::temp_dir("kb");
  const std::string path = knowledge_base_path(dir.string(), 12);
  CHECK(std::filesystem::path(path).filename() == "obj_000012.safetensors");
  KnowledgeBase k = kb;
  k.radius = 42.5;
  k.encoder = "abc";
  save_knowledge_base(path, k);
  const KnowledgeBase r = load_knowledge_base(path);
  CHECK(r.obj_id == 12);
  CHECK(r.radius == 42.5);
  CHECK(r.encoder == "abc");
  CHECK(r.input_normalization == "imagenet");
  CHECK(r.features.to_floats() == kb.features.to_floats());
  CHECK(r.rows(4).shape() == Shape{20, 27 + 3 + 8});
  k.input_normalization = "per_crop";
  save_knowledge_base(path, k);
  CHECK(load_knowledge_base(path).input_normalization == "per_crop");
  // A KB file from before the normalisation was recorded: its renders were ImageNet-normalised.
  SafetensorsMetadata meta;
  const std::map<std::string, Tensor> tensors = load_safetensors(path, &meta);
  meta.erase("input_normalization");
  save_safetensors(path, tensors, meta);
  CHECK(load_knowledge_base(path).input_normalization == "imagenet");
  std::ofstream(path) << "not a safetensors file";
  CHECK_THROWS_WITH(load_knowledge_base(path), Catch::Contains(path));
  std::filesystem::remove_all(dir);
}
