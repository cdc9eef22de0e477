#include "models/model_config.h"

#include <algorithm>

#include "core/strict_json.h"
#include "models/dino_upsample.h"

namespace rag6d {

namespace {
void require(bool ok, const std::string& where, const std::string& what) {
  if (!ok) throw ConfigError(where + ": " + what);
}

void validate_resnet(const ResNetConfig& r, const std::string& where) {
  require(r.arch == "resnet", where + ".arch", "expected \"resnet\", got \"" + r.arch + "\"");
  const int depths[] = {18, 34, 50, 101, 152};
  require(std::find(std::begin(depths), std::end(depths), r.depth) != std::end(depths), where + ".depth",
          "must be 18, 34, 50, 101 or 152, got " + std::to_string(r.depth));
  require(r.groups >= 1 && r.width_per_group >= 1, where, "groups and width_per_group must be positive");
  require(r.depth >= 50 || (r.groups == 1 && r.width_per_group == 64), where,
          "BasicBlock ResNets (18, 34) support only groups 1 and width_per_group 64");
}
}  // namespace

void validate_model_config(const ModelConfig& m, const KbConfig& kb, const std::string& where) {
  const std::string at = where + ": model";
  require(m.variant == "rag6d" || m.variant == "surfemb", at + ".variant",
          "expected \"rag6d\" or \"surfemb\", got \"" + m.variant + "\"");
  require(m.crop >= 16 && m.crop % 8 == 0, at + ".crop", "must be a multiple of 8, got " + std::to_string(m.crop));
  require(m.emb_dim >= 1, at + ".emb_dim", "must be positive");
  require(m.input_normalization == "per_crop" || m.input_normalization == "imagenet", at + ".input_normalization",
          "expected \"per_crop\" or \"imagenet\", got \"" + m.input_normalization + "\"");
  validate_resnet(m.trunk, at + ".trunk");
  require(m.query_decoder.size() == 4, at + ".query_decoder",
          "needs 4 stages (crop/8, crop/4 with layer1, crop/2 with the stem, crop), got " +
              std::to_string(m.query_decoder.size()));
  for (const auto& s : m.query_decoder)
    require(s.mid > 0 && s.out > 0, at + ".query_decoder", "widths must be positive");
  require(m.mask_decoder.size() == 4, at + ".mask_decoder",
          "needs 4 widths (crop/8, crop/4, crop/2, crop), got " + std::to_string(m.mask_decoder.size()));
  require(m.keys.omega_0 > 0, at + ".keys.omega_0", "must be positive");
  for (const SirenWidths* s : {&m.keys.geometry, &m.keys.visual, &m.keys.fusion})
    require(s->hidden > 0 && s->layers >= 1 && s->out > 0, at + ".keys",
            "Siren widths and layer counts must be positive");
  if (m.variant == "surfemb") {
    require(m.keys.geometry.out == m.emb_dim, at + ".keys.geometry.out",
            "the surfemb variant's keys come from S_g alone, so its width must equal emb_dim (" +
                std::to_string(m.emb_dim) + ")");
    return;
  }
  validate_resnet(m.global, at + ".global");
  const VitConfig& v = m.vit;
  require(v.arch == "dinov2", at + ".vit.arch", "expected \"dinov2\", got \"" + v.arch + "\"");
  require(v.embed_dim > 0 && v.heads > 0 && v.embed_dim % v.heads == 0, at + ".vit",
          "embed_dim must be a positive multiple of heads");
  require(
      v.patch > 0 && m.crop % v.patch == 0, at + ".vit.patch",
      "the crop (" + std::to_string(m.crop) + ") must be a multiple of the patch (" + std::to_string(v.patch) + ")");
  require(kb.render_size % v.patch == 0, where + ": kb.render_size", "must be a multiple of the ViT patch");
  dino_upsample_geometry(m.crop / v.patch, m.crop / 8, at);  // throws when no ConvTranspose2d fits
  require(m.respc.self_attention_heads > 0 && m.respc.self_attention_dim % m.respc.self_attention_heads == 0,
          at + ".respc.self_attention_dim", "must be a multiple of self_attention_heads");
  require(m.respc.cross_attention_heads > 0, at + ".respc.cross_attention_heads", "must be positive");
  require(m.keys.fusion.out == m.emb_dim, at + ".keys.fusion.out",
          "keys must have the query width emb_dim (" + std::to_string(m.emb_dim) + ")");
  require(kb.points >= 4 && kb.posenc_frequencies >= 0 && kb.view_level >= 0 && kb.view_level <= 2, where + ": kb",
          "points >= 4, posenc_frequencies >= 0 and view_level in 0..2");
  require(kb.features == "vit" || kb.features == "network", where + ": kb.features",
          "expected \"vit\" or \"network\", got \"" + kb.features + "\"");
  if (kb.features == "network") {
    require(kb.refresh_every >= 1, where + ": kb.refresh_every", "must be positive");
    require(kb.render_size == m.crop, where + ": kb.render_size",
            "must equal model.crop (" + std::to_string(m.crop) + ") with kb.features \"network\": the network sees "
            "the views as it sees its crops");
  }
}

}  // namespace rag6d
