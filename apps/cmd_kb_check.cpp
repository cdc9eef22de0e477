// rag6d kb-check: the nearest-neighbour retrieval check of a config's ViT features, or with
// --checkpoint of a kb.features = "network" run's own F_i and KB (train/retrieval_check.h), on
// rendered and, when given, real annotated crops.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "apps/vit_objects.h"
#include "core/atomic_file.h"
#include "core/input_file.h"
#include "models/encoders.h"
#include "train/checkpoint.h"
#include "train/knowledge_base_builder.h"
#include "train/network_knowledge_base.h"
#include "train/pixel_features.h"
#include "train/retrieval_check.h"
#include "train/run_model.h"

namespace rag6d::cli {

namespace {

nlohmann::json scores_json(const RetrievalScores& s) {
  return {{"views", s.views},
          {"pixels", s.pixels},
          {"object_accuracy", s.object_accuracy},
          {"chance_object_accuracy", s.chance_object},
          {"point_accuracy", s.point_accuracy},
          {"median_point_error", s.median_point_error}};
}

void print_scores(const char* what, const RetrievalScores& s, double near) {
  std::printf("%-9s %5lld views %6lld px   object %.3f (chance %.3f)   point within %.2f %.3f   median error %.3f\n",
              what, static_cast<long long>(s.views), static_cast<long long>(s.pixels), s.object_accuracy,
              s.chance_object, near, s.point_accuracy, s.median_point_error);
}

int run_kb_check(const Args& args) {
  const LoadedConfig config = load_run_config(args.get("config"));
  require_vit(config, "kb-check");
  const int per_object = args.get_int("views");
  if (per_object <= 0) throw UsageError("--views must be positive");
  if (args.has("real")) check_input_folder(args.get("real"), "the --real scene folder");
  if (args.has("out")) check_output_file(args.get("out"));
  ViewBackgrounds backgrounds = args.has("textures") ? ViewBackgrounds(args.get("textures")) : ViewBackgrounds();
  const ViewObjects objects = load_view_objects(config, args.get("models"));

  const std::string& normalization = config.config.model.input_normalization;
  Renderer renderer;
  std::vector<KnowledgeBase> kbs;
  PixelFeatureFunction features;
  std::string weights;
  std::shared_ptr<nn::VisionTransformer> vit;
  RunModel run;
  if (args.has("checkpoint")) {
    // A network-feature KB is the checkpoint's, and the queries are the checkpoint's F_i.
    if (config.config.kb.features != "network")
      throw UsageError("--checkpoint needs a config with kb.features \"network\" (" + config.path +
                       " has \"" + config.config.kb.features + "\": its KB is the frozen ViT's, the same at every step)");
    if (args.has("weights")) throw UsageError("--weights and --checkpoint exclude each other");
    weights = args.get("checkpoint");
    check_input_file(weights);
    run = build_run_model(config);
    load_checkpoint(weights, *run.model, nullptr);
    for (int id : objects.obj_ids) {
      if (!run.knowledge.count(id))
        throw UsageError("object " + std::to_string(id) + " of " + objects.models_dir + " is not one of " +
                         config.path + "'s objects");
      KnowledgeBase kb = run.knowledge.at(id);
      kb.features = (*run.model->network_knowledge)[run.model->keys->object_index(id)].features;
      kbs.push_back(std::move(kb));
    }
    features = [&](const cv::Mat& rgb, const std::vector<cv::Point>& pixels) {
      return network_pixel_features(*run.model, rgb, pixels, normalization);
    };
  } else {
    VitConfig vit_config = config.config.model.vit;
    if (args.has("weights")) vit_config.weights = args.get("weights") == "random" ? "" : args.get("weights");
    vit = make_vit(vit_config, args.has("weights") ? "." : config.base_dir);
    weights = vit_config.weights.empty() ? "random" : vit_config.weights;
    const std::string encoder = weights_fingerprint(*vit);
    for (size_t i = 0; i < objects.meshes.size(); ++i)
      kbs.push_back(build_knowledge_base(objects.meshes[i], objects.obj_ids[i], *vit, encoder, normalization,
                                         config.config.kb, renderer));
    features = [&](const cv::Mat& rgb, const std::vector<cv::Point>& pixels) {
      return pixel_features(*vit, rgb, pixels, normalization);
    };
  }

  RetrievalCheckOptions options;
  options.seed = static_cast<uint64_t>(args.get_int("seed"));
  options.near = args.get_double("near");
  if (!(options.near > 0)) throw UsageError("--near must be positive");
  ObjectViewOptions view_options;
  view_options.size = config.config.model.crop;
  ObjectViewRenderer views(objects.meshes, renderer, std::move(backgrounds), view_options);
  // Another stream than pretraining's (seed, step) generators.
  Generator rng(derive_seed(options.seed, {0x6b63686b}));
  std::vector<ObjectView> rendered;
  for (int object = 0; object < views.objects(); ++object)
    for (int k = 0; k < per_object; ++k) rendered.push_back(views.render(object, rng));
  nlohmann::json out = {{"config", config.path},
                        {"weights", weights},
                        {"input_normalization", normalization},
                        {"near", options.near}};
  const RetrievalScores r = retrieval_scores(features, kbs, rendered, options);
  out["rendered"] = scores_json(r);
  print_scores("rendered", r, options.near);
  if (args.has("real")) {
    const std::vector<ObjectView> real = scene_views(args.get("real"), objects.meshes, objects.obj_ids, renderer,
                                                     config.config.model.crop, config.config.dataset.crop_scale);
    const RetrievalScores s = retrieval_scores(features, kbs, real, options);
    out["real"] = scores_json(s);
    print_scores("real", s, options.near);
  }
  if (args.has("out")) write_text_atomically(args.get("out"), out.dump(2) + "\n");
  return 0;
}

}  // namespace

const Command cmd_kb_check{
    "kb-check",
    "Check that a config's ViT features mean something before training on them.\n"
    "Builds every object's knowledge base in memory, then lets the feature of each sampled pixel of\n"
    "rendered (and --real annotated) crops retrieve its nearest KB point over all objects (cosine):\n"
    "prints how often it is on the right object, and within --near (normalised coordinates) of the\n"
    "pixel's surface point. A random ViT scores near chance. With --checkpoint of a kb.features\n"
    "\"network\" run, the KB and the pixel features are that network's own F_i.",
    {{"config", "CFG", "run config (JSON)", "", true},
     {"models", "DIR", "CAD models folder with models_info.json (default: the config's dataset models)", ""},
     {"weights", "FILE", "ViT weights instead of model.vit.weights ('random': none)", ""},
     {"checkpoint", "FILE", "a kb.features \"network\" run's checkpoint: check its KB and F_i instead", ""},
     {"textures", "DIR", "photographs for the rendered crops' backgrounds (default: procedural)", ""},
     {"views", "N", "rendered crops per object", "16"},
     {"real", "DIR", "a BOP scene folder (rgb/, scene_camera.json, scene_gt.json, scene_gt_info.json)", ""},
     {"near", "R", "a retrieved point this close to the pixel's (normalised coordinates) is right", "0.2"},
     {"seed", "S", "seed of the rendered crops and pixels", "7"},
     {"out", "FILE", "also write the scores as JSON", ""}},
    run_kb_check};

}  // namespace rag6d::cli
