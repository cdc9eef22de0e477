#include "models/knowledge_base.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "core/ops.h"
#include "core/random.h"
#include "core/safetensors.h"

namespace rag6d {

Tensor positional_encoding(const Tensor& points, int frequencies) {
  std::vector<Tensor> parts = {points};
  for (int k = 0; k < frequencies; ++k) {
    const Tensor scaled = mul(points, std::ldexp(M_PI, k));  // 2^k pi p
    parts.push_back(sin(scaled));
    parts.push_back(cos(scaled));
  }
  return cat(parts, 1);
}

Tensor KnowledgeBase::rows(int posenc_frequencies) const {
  return cat({positional_encoding(points, posenc_frequencies), colors, features}, 1);
}

KnowledgeBase random_knowledge_base(int obj_id, int64_t points, int64_t feature_width, uint64_t seed) {
  Generator gen(seed);
  KnowledgeBase kb;
  kb.obj_id = obj_id;
  const Tensor p = randn({points, 3}, gen);
  kb.points = div(p, sqrt(sum(mul(p, p), {1}, true)));
  kb.normals = kb.points.clone();
  kb.colors = rand({points, 3}, gen);
  kb.features = randn({points, feature_width}, gen);
  return kb;
}

std::string knowledge_base_path(const std::string& dir, int obj_id) {
  char name[40];
  std::snprintf(name, sizeof(name), "obj_%06d.safetensors", obj_id);
  return (std::filesystem::path(dir) / name).string();
}

void save_knowledge_base(const std::string& path, const KnowledgeBase& kb) {
  SafetensorsMetadata meta;
  meta["format"] = "rag6d-knowledge-base-1";
  meta["obj_id"] = std::to_string(kb.obj_id);
  char sphere[128];
  std::snprintf(sphere, sizeof(sphere), "%.17g %.17g %.17g %.17g", kb.center[0], kb.center[1], kb.center[2], kb.radius);
  meta["bounding_sphere_mm"] = sphere;
  meta["encoder"] = kb.encoder;
  meta["input_normalization"] = kb.input_normalization;
  meta["views_seen_min"] = std::to_string(kb.views_seen_min);
  save_safetensors(
      path, {{"points", kb.points}, {"normals", kb.normals}, {"colors", kb.colors}, {"features", kb.features}}, meta);
}

KnowledgeBase load_knowledge_base(const std::string& path) {
  SafetensorsMetadata meta;
  std::map<std::string, Tensor> t = load_safetensors(path, &meta);
  auto fail = [&](const std::string& what) -> std::runtime_error {
    return std::runtime_error(path + ": not a rag6d knowledge base (" + what + "); rebuild it with `rag6d kb`");
  };
  if (meta["format"] != "rag6d-knowledge-base-1") throw fail("format metadata is '" + meta["format"] + "'");
  KnowledgeBase kb;
  for (const char* key : {"points", "normals", "colors", "features"})
    if (!t.count(key)) throw fail(std::string("missing tensor '") + key + "'");
  kb.points = t["points"];
  kb.normals = t["normals"];
  kb.colors = t["colors"];
  kb.features = t["features"];
  const int64_t n = kb.points.size(0);
  for (const Tensor* x : {&kb.points, &kb.normals, &kb.colors})
    if (x->dim() != 2 || x->size(0) != n || x->size(1) != 3) throw fail("points, normals and colors must be (N, 3)");
  if (kb.features.dim() != 2 || kb.features.size(0) != n) throw fail("features must be (N, D)");
  try {
    kb.obj_id = std::stoi(meta["obj_id"]);
    kb.views_seen_min = std::stoi(meta["views_seen_min"]);
  } catch (const std::exception&) {
    throw fail("bad obj_id or views_seen_min metadata");
  }
  if (std::sscanf(meta["bounding_sphere_mm"].c_str(), "%lf %lf %lf %lf", &kb.center[0], &kb.center[1], &kb.center[2],
                  &kb.radius) != 4 ||
      !(kb.radius > 0))
    throw fail("bad bounding_sphere_mm metadata");
  kb.encoder = meta["encoder"];
  const auto normalization = meta.find("input_normalization");
  if (normalization != meta.end()) kb.input_normalization = normalization->second;
  return kb;
}

}  // namespace rag6d
