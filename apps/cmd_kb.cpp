// rag6d kb: builds the knowledge base of every object of a run config (train/knowledge_bases.h).
#include <chrono>
#include <cstdio>

#include "apps/commands.h"
#include "core/log.h"
#include "models/encoders.h"
#include "train/knowledge_bases.h"

namespace rag6d::cli {

namespace {

int run_kb(const Args& args) {
  const LoadedConfig config = load_run_config(args.get("config"));
  if (config.config.model.variant != "rag6d") {
    std::printf("model.variant is \"%s\": this model uses no knowledge base, nothing to build\n",
                config.config.model.variant.c_str());
    return 0;
  }
  const auto start = std::chrono::steady_clock::now();
  warn_once(random_encoders_warning(config.config.model, true));  // the knowledge base uses the frozen ViT alone
  auto vit = make_vit(config.config.model.vit, config.base_dir);
  const KnowledgeBaseBuildReport report = build_run_knowledge_bases(
      config, *vit, args.flag("force"), [&](int done, int total, int id, const std::string& status) {
        if (quiet()) return;
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("[%d/%d] object %d: %s (%.1f s)\n", done, total, id, status.c_str(), s);
        std::fflush(stdout);
      });
  std::printf("knowledge bases in %s: %d built, %d up to date\n", run_kb_dir(config).c_str(), report.built,
              report.up_to_date);
  return 0;
}

}  // namespace

const Command cmd_kb{
    "kb",
    "Build the CAD knowledge base of every object of a run config.\n"
    "Renders views, runs the frozen ViT and writes one safetensors file per object into the config's\n"
    "kb.out folder. Up-to-date knowledge bases (same encoder and point count) are kept.",
    {{"config", "CFG", "run config (JSON)", "", true}, {"force", "", "rebuild even when up to date", ""}},
    run_kb};

}  // namespace rag6d::cli
