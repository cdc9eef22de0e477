#include <catch2/catch.hpp>

#include <fstream>

#include "core/safetensors.h"
#include "core/strict_json.h"
#include "models/encoders.h"
#include "test_data.h"
#include "train/knowledge_bases.h"
#include "train/test_datasets.h"

using namespace rag6d;
namespace fs = std::filesystem;

namespace {
// configs/tiny.json over the tiny synthetic split, with small knowledge bases in root/kb.
LoadedConfig tiny_kb_run(const fs::path& root, const std::string& input_normalization) {
  nlohmann::json c = read_json_file(test::source_dir() + "/configs/tiny.json");
  c["dataset"] = {{"root", "data"}, {"models", "../objects/models"}};
  c["kb"]["out"] = "kb";
  c["kb"]["points"] = 32;
  c["model"]["input_normalization"] = input_normalization;
  const std::string path = (root / (input_normalization + ".json")).string();
  std::ofstream(path) << c.dump(1);
  return load_run_config(path);
}
}  // namespace

TEST_CASE("a run refuses knowledge bases rendered under another input normalisation and names the file") {
  const fs::path root = test::temp_dir("knowledge_bases");
  test::write_tiny_train_split(root, 1, 1);
  const LoadedConfig per_crop = tiny_kb_run(root, "per_crop"), imagenet = tiny_kb_run(root, "imagenet");
  auto vit = make_vit(per_crop.config.model.vit, per_crop.base_dir);
  const std::string encoder = weights_fingerprint(*vit);
  const int64_t width = vit->options.embed_dim;
  const std::vector<int> ids = run_object_ids(per_crop);
  REQUIRE(!ids.empty());

  CHECK(build_run_knowledge_bases(per_crop, *vit, false).built == static_cast<int>(ids.size()));
  CHECK(load_run_knowledge_bases(per_crop, encoder, width).size() == ids.size());
  const std::string first = knowledge_base_path(run_kb_dir(per_crop), ids.front());
  CHECK_THROWS_WITH(load_run_knowledge_bases(imagenet, encoder, width),
                    Catch::Contains(first) && Catch::Contains("input_normalization \"per_crop\"") &&
                        Catch::Contains("asks for \"imagenet\"") && Catch::Contains("rag6d kb --config"));

  // `rag6d kb` rebuilds them for the other setting.
  CHECK(build_run_knowledge_bases(imagenet, *vit, false).built == static_cast<int>(ids.size()));
  CHECK(load_run_knowledge_bases(imagenet, encoder, width).size() == ids.size());
  CHECK(build_run_knowledge_bases(imagenet, *vit, false).up_to_date == static_cast<int>(ids.size()));

  // A KB file from before the setting was recorded counts as ImageNet-normalised.
  SafetensorsMetadata meta;
  const auto tensors = load_safetensors(first, &meta);
  meta.erase("input_normalization");
  save_safetensors(first, tensors, meta);
  CHECK(load_run_knowledge_bases(imagenet, encoder, width).size() == ids.size());
  CHECK_THROWS_WITH(load_run_knowledge_bases(per_crop, encoder, width),
                    Catch::Contains(first) && Catch::Contains("\"imagenet\""));
  fs::remove_all(root);
}
