#include "train/knowledge_bases.h"

#include <filesystem>

#include "bop/bop_dataset.h"
#include "bop/bop_models_info.h"
#include "core/atomic_file.h"
#include "models/encoders.h"
#include "render/renderer.h"
#include "train/knowledge_base_builder.h"

namespace rag6d {

namespace fs = std::filesystem;

std::string run_models_dir(const LoadedConfig& c) {
  return (fs::path(c.resolve(c.config.dataset.root)) / c.config.dataset.models).lexically_normal().string();
}

std::string run_kb_dir(const LoadedConfig& c) { return c.resolve(c.config.kb.out); }

std::vector<int> run_object_ids(const LoadedConfig& c) {
  const std::string info_path = run_models_dir(c) + "/models_info.json";
  const bop::ModelsInfo info = bop::read_models_info(info_path);
  if (c.config.dataset.obj_ids.empty()) {
    std::vector<int> ids;
    for (const auto& entry : info) ids.push_back(entry.first);
    return ids;
  }
  for (int id : c.config.dataset.obj_ids)
    if (!info.count(id))
      throw std::runtime_error(c.path + ": dataset.obj_ids lists object " + std::to_string(id) + ", which " +
                               info_path + " does not have");
  return c.config.dataset.obj_ids;
}

namespace {
std::string stale_reason(const KnowledgeBase& kb, const LoadedConfig& c, const std::string& encoder, int64_t width) {
  if (kb.encoder != encoder)
    return "it was built with another encoder (fingerprint " + kb.encoder + ", the config's ViT has " + encoder + ")";
  const std::string& normalization = c.config.model.input_normalization;
  if (kb.input_normalization != normalization)
    return "its renders reached the ViT with model.input_normalization \"" + kb.input_normalization +
           "\", the config asks for \"" + normalization + "\"";
  const int64_t points = c.config.kb.points;
  if (kb.size() != points)
    return "it has " + std::to_string(kb.size()) + " points, the config asks for " + std::to_string(points);
  if (kb.features.size(1) != width)
    return "its features are " + std::to_string(kb.features.size(1)) + " wide, the ViT gives " + std::to_string(width);
  return "";
}
}  // namespace

std::string run_model_path(const LoadedConfig& c, int obj_id) {
  return run_models_dir(c) + "/obj_" + bop::six_digits(obj_id) + ".ply";
}

KnowledgeBaseBuildReport build_run_knowledge_bases(
    const LoadedConfig& c, nn::VisionTransformer& vit, bool force,
    const std::function<void(int, int, int, const std::string&)>& progress) {
  const std::vector<int> ids = run_object_ids(c);
  const std::string dir = run_kb_dir(c), encoder = weights_fingerprint(vit);
  create_output_folder(dir, "the knowledge-base folder");
  Renderer renderer;
  KnowledgeBaseBuildReport report;
  for (size_t i = 0; i < ids.size(); ++i) {
    const std::string path = knowledge_base_path(dir, ids[i]);
    if (!force && fs::exists(path)) {
      try {
        if (stale_reason(load_knowledge_base(path), c, encoder, vit.options.embed_dim).empty()) {
          ++report.up_to_date;
          if (progress) progress(static_cast<int>(i + 1), static_cast<int>(ids.size()), ids[i], "up to date");
          continue;
        }
      } catch (const std::exception&) {
        // unreadable: rebuild it
      }
    }
    const KnowledgeBase kb = build_knowledge_base(load_mesh(run_model_path(c, ids[i])), ids[i], vit, encoder,
                                                  c.config.model.input_normalization, c.config.kb, renderer);
    save_knowledge_base(path, kb);
    ++report.built;
    if (progress) progress(static_cast<int>(i + 1), static_cast<int>(ids.size()), ids[i], "built");
  }
  return report;
}

std::map<int, KnowledgeBase> load_run_knowledge_bases(const LoadedConfig& c, const std::string& encoder,
                                                      int64_t feature_width) {
  std::map<int, KnowledgeBase> out;
  const std::string dir = run_kb_dir(c);
  for (int id : run_object_ids(c)) {
    const std::string path = knowledge_base_path(dir, id);
    if (!fs::exists(path))
      throw std::runtime_error(path + ": no knowledge base for object " + std::to_string(id) +
                               "; build them with `rag6d kb --config " + c.path + "`");
    KnowledgeBase kb = load_knowledge_base(path);
    const std::string reason = stale_reason(kb, c, encoder, feature_width);
    if (!reason.empty())
      throw std::runtime_error(path + ": stale knowledge base: " + reason + "; rebuild with `rag6d kb --config " +
                               c.path + "`");
    out[id] = std::move(kb);
  }
  return out;
}

}  // namespace rag6d
