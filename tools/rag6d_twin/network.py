"""The RAG-6DPose network of rag6d (models/rag6d_model.h) in PyTorch, for any model config, and
its "surfemb" ablation (no knowledge base: decoders on the trunk's layer2, one output slice and
one key Siren per object; rag6d has the slices too with model.object_slices). Parameter names and order are rag6d's state dict (models/*.h).
"""
import math

import torch
import torch.nn as nn

from dinov2_reference import DinoVisionTransformer
from rag6d_twin.layers import DoubleConv, MultiheadAttention, PointNet, ResNet, Siren, upsample2x

IMAGENET_MEAN, IMAGENET_STD = (0.485, 0.456, 0.406), (0.229, 0.224, 0.225)


def normalize_imagenet(rgb01):
    mean = torch.tensor(IMAGENET_MEAN, dtype=rgb01.dtype).view(1, 3, 1, 1)
    std = torch.tensor(IMAGENET_STD, dtype=rgb01.dtype).view(1, 3, 1, 1)
    return (rgb01 - mean) / std


def positional_encoding(points, frequencies):
    """NeRF encoding of (N, 3) points: [p, sin(2^k pi p), cos(2^k pi p) for k < frequencies]."""
    parts = [points]
    for k in range(frequencies):
        scaled = points * math.ldexp(math.pi, k)
        parts += [torch.sin(scaled), torch.cos(scaled)]
    return torch.cat(parts, 1)


def knowledge_base_rows(kb, frequencies, with_features=True):
    """F_b (N, posenc + 3 + D) of a knowledge base {points, colors, features}; without the features
    the fixed part [posenc, rgb] of kb.features = "network"."""
    parts = [positional_encoding(kb["points"], frequencies), kb["colors"]]
    return torch.cat(parts + [kb["features"]] if with_features else parts, 1)


def dino_upsample_geometry(patches, grid):
    """(padding, output_padding) of the ConvTranspose2d(k=3, s=2) mapping P patches to G cells."""
    for padding in range(4):
        for output_padding in range(2):
            if 2 * patches + 1 - 2 * padding + output_padding == grid:
                return padding, output_padding
    raise ValueError(f"no ConvTranspose2d(k=3, s=2) maps {patches} patches to a {grid} grid")


def make_vit(vit):
    """The frozen DINOv2 ViT of a "vit" config block (pos_embed of DINOv2's 37 x 37 grid)."""
    registers = vit["registers"]
    net = DinoVisionTransformer(37 * vit["patch"], vit["patch"], vit["embed_dim"], vit["depth"], vit["heads"],
                                vit["mlp_ratio"], registers, 0.0 if registers else 0.1, registers > 0)
    net.eval()
    net.requires_grad_(False)
    return net


class Respc(nn.Module):
    """Self-attention over the KB points, PointNet with the global feature, cross-attention from
    the pixels (models/respc.h)."""

    def __init__(self, respc, kb_width, image_width, global_width):
        super().__init__()
        sa = respc["self_attention_dim"]
        self.self_attention = MultiheadAttention(sa, respc["self_attention_heads"], kb_width, kb_width, kb_width,
                                                 fused=kb_width == sa)
        self.pointnet = PointNet([sa + global_width] + list(respc["pointnet_hidden"]) + [image_width])
        self.cross_attention = MultiheadAttention(image_width, respc["cross_attention_heads"])
        # respc.self_attention_skip: F_sa = SelfAttention(F_b) + W F_b (registered last, as in rag6d)
        self.self_attention_skip = nn.Linear(kb_width, sa) if respc.get("self_attention_skip", False) else None

    def self_attend(self, kb_rows):
        attended = self.self_attention(kb_rows, kb_rows, kb_rows)
        return attended if self.self_attention_skip is None else attended + self.self_attention_skip(kb_rows)

    def point_features(self, f_sa, f_g):
        """-> F_pn (B, N_p, C), the cross-attention's keys and values."""
        glob = f_g.unsqueeze(2).expand(f_sa.shape[0], f_g.shape[1], f_sa.shape[1])
        return self.pointnet(torch.cat([f_sa.transpose(1, 2), glob], 1)).transpose(1, 2)

    def attend(self, f_i, f_pn):
        B, C, H, W = f_i.shape
        pixels = f_i.flatten(2).transpose(1, 2)
        return self.cross_attention(pixels, f_pn, f_pn).transpose(1, 2).reshape(B, C, H, W)

    def retrieval_logits(self, pixels, f_pn):
        """pixels (B, L, C) of F_i -> the cross-attention's logits (B, heads, L, N_p)."""
        return self.cross_attention.attention_logits(pixels, f_pn)


class QueryDecoder(nn.Module):
    def __init__(self, in_channels, layer1_channels, stem_channels, widths, emb_dim):
        super().__init__()
        skips = [0, layer1_channels, stem_channels, 0]
        stages, channels = [], in_channels
        for w, skip in zip(widths, skips):
            stages.append(DoubleConv(channels + skip, w["mid"], w["out"]))
            channels = w["out"]
        self.stages = nn.ModuleList(stages)
        self.head = nn.Conv2d(channels, emb_dim, 1)

    def forward(self, x, layer1, stem):
        y = self.stages[0](x)
        y = self.stages[1](torch.cat([upsample2x(y), layer1], 1))
        y = self.stages[2](torch.cat([upsample2x(y), stem], 1))
        y = self.stages[3](upsample2x(y))
        return self.head(y)


class MaskDecoder(nn.Module):
    """No skips (the paper), or with the query decoder's (model.mask_skips: layer1_channels > 0)."""

    def __init__(self, in_channels, widths, out_channels=1, layer1_channels=0, stem_channels=0):
        super().__init__()
        self.skips = layer1_channels > 0
        stages, channels = [], in_channels
        for w, skip in zip(widths, [0, layer1_channels, stem_channels, 0]):
            stages.append(DoubleConv(channels + skip, w, w))
            channels = w
        self.stages = nn.ModuleList(stages)
        self.head = nn.Conv2d(channels, out_channels, 1)

    def forward(self, x, layer1=None, stem=None):
        y = self.stages[0](x)
        for i, stage in enumerate(self.stages[1:], 1):
            y = upsample2x(y)
            if self.skips and i in (1, 2):
                y = torch.cat([y, layer1 if i == 1 else stem], 1)
            y = stage(y)
        return self.head(y)


class ObjectKeyFeatures(nn.Module):
    """An object's KB points (buffer) and the learnable copy F_b' of their visual features."""

    def __init__(self, points, visual_features):
        super().__init__()
        self.register_buffer("points", points.clone())
        self.visual_features = nn.Parameter(visual_features.clone())


def _siren(in_features, widths, omega_0):
    return Siren(in_features, widths["hidden"], widths["layers"], widths["out"], omega_0)


class ObjectKnowledgeFeatures(nn.Module):
    """kb.features = "network": an object's KB features (N_p, F_i width), a buffer that rag6d's
    training recomputes from the network itself and saves with the checkpoint."""

    def __init__(self, points, width):
        super().__init__()
        self.register_buffer("features", torch.zeros(points, width))


class KeyModel(nn.Module):
    """k = S_i(concat(S_g(p), S_v(F_b'[nearest KB point]))); surfemb: k = S_g,object(p) (models/key_model.h)."""

    def __init__(self, keys, use_kb, visual_dim, objects):
        super().__init__()
        self.obj_ids = sorted(objects)
        self.use_knowledge_base = use_kb
        omega = keys["omega_0"]
        if use_kb:
            self.objects = nn.ModuleList(
                [ObjectKeyFeatures(objects[i]["points"], objects[i]["features"]) for i in self.obj_ids])
            self.geometry = _siren(3, keys["geometry"], omega)
            self.visual = _siren(visual_dim, keys["visual"], omega)
            self.fusion = _siren(keys["geometry"]["out"] + keys["visual"]["out"], keys["fusion"], omega)
        else:
            self.object_geometry = nn.ModuleList([_siren(3, keys["geometry"], omega) for _ in self.obj_ids])

    def object_index(self, obj_id):
        if obj_id not in self.obj_ids:
            raise ValueError(f"KeyModel: object {obj_id} is not one of the model's objects {self.obj_ids}")
        return self.obj_ids.index(obj_id)

    def nearest_kb_points(self, obj_id, points, chunk=1024):
        kb = self.objects[self.object_index(obj_id)].points
        with torch.no_grad():
            return torch.cat([((p[:, None, :] - kb[None]) ** 2).sum(-1).argmin(1) for p in points.split(chunk)])

    def forward(self, obj_id, points):
        index = self.object_index(obj_id)
        if not self.use_knowledge_base:
            return self.object_geometry[index](points)
        f = self.objects[index].visual_features.index_select(0, self.nearest_kb_points(obj_id, points))
        return self.fusion(torch.cat([self.geometry(points), self.visual(f)], 1))


class Rag6dTwin(nn.Module):
    """config: {"model": ..., "kb": ...} as `rag6d config --check` prints them; knowledge:
    {obj_id: {points, colors, features}} (only the ids matter for "surfemb"). The frozen ViT is
    not in the state dict (as in rag6d): load its DINOv2 weights into `.vit` separately."""

    def __init__(self, config, knowledge):
        super().__init__()
        m, kb = config["model"], config["kb"]
        if m["variant"] not in ("rag6d", "surfemb"):
            raise ValueError(f"model.variant {m['variant']!r} is not 'rag6d' or 'surfemb'")
        self.config, self.use_kb = config, m["variant"] == "rag6d"
        self.crop, self.emb_dim, self.posenc = m["crop"], m["emb_dim"], kb["posenc_frequencies"]
        self.trunk = ResNet(m["trunk"]["depth"], m["trunk"]["groups"], m["trunk"]["width_per_group"], stages=2)
        layer1_ch, layer2_ch = self.trunk.stage_channels
        decoder_in, visual_dim = layer2_ch, 0
        if self.use_kb:
            v = m["vit"]
            visual_dim = D = v["embed_dim"]
            self.patches = m["crop"] // v["patch"]
            padding, output_padding = dino_upsample_geometry(self.patches, m["crop"] // 8)
            self.vit_upsample = nn.ConvTranspose2d(D, D, 3, 2, padding, output_padding)
            g = m["global"]
            # rag6d's name "global" is a Python keyword: registered by name, reached as self.global_net.
            self.add_module("global", ResNet(g["depth"], g["groups"], g["width_per_group"], stages=4))
            image_ch = layer2_ch + D
            self.network_kb = kb.get("features", "vit") == "network"
            if self.network_kb:  # F_b' starts as zeros of the F_i width until rag6d's first KB refresh
                visual_dim = image_ch
                knowledge = {i: dict(base, features=torch.zeros(base["points"].shape[0], image_ch))
                             for i, base in knowledge.items()}
                self.knowledge = nn.ModuleList(
                    [ObjectKnowledgeFeatures(knowledge[i]["points"].shape[0], image_ch) for i in sorted(knowledge)])
            kb_width = 3 + 6 * kb["posenc_frequencies"] + 3 + visual_dim
            self.respc = Respc(m["respc"], kb_width, image_ch, self.global_net.stage_channels[3])
            decoder_in = 2 * image_ch
            for obj_id, base in knowledge.items():
                rows = knowledge_base_rows(base, self.posenc, with_features=not self.network_kb)
                self.register_buffer(f"_kb_rows_{obj_id}", rows, persistent=False)
            # Not a submodule: frozen and outside the state dict.
            self.__dict__["vit"] = make_vit(v)
        # One output slice per object: the "surfemb" variant, and rag6d's with model.object_slices.
        self.object_slices = not self.use_kb or m.get("object_slices", False)
        slices = len(knowledge) if self.object_slices else 1
        self.query_decoder = QueryDecoder(decoder_in, layer1_ch, 64, m["query_decoder"], m["emb_dim"] * slices)
        skips = m.get("mask_skips", False)
        # Per slice: the visible mask, and with model.whole_mask the whole silhouette after it.
        self.mask_channels = 2 if m.get("whole_mask", False) else 1
        self.mask_decoder = MaskDecoder(decoder_in, m["mask_decoder"], slices * self.mask_channels,
                                        layer1_ch if skips else 0, 64 if skips else 0)
        self.keys = KeyModel(m["keys"], self.use_kb, visual_dim, knowledge)

    @property
    def global_net(self):
        return self._modules["global"]

    def kb_rows(self, obj_id):
        rows = getattr(self, f"_kb_rows_{obj_id}")
        if not self.network_kb:
            return rows
        return torch.cat([rows, self.knowledge[self.keys.object_index(obj_id)].features], 1)

    def forward(self, images, obj_ids):
        """images (B, 3, crop, crop) ImageNet-normalised -> (queries (B, E, crop, crop), mask logits
        (B, 1, crop, crop), whole-silhouette logits (B, 1, crop, crop) with model.whole_mask, else None)."""
        out = self.outputs(images, obj_ids)
        return out["queries"], out["mask_logits"], out["whole_mask_logits"]

    def outputs(self, images, obj_ids):
        """forward's outputs by name, with the rag6d variant's ReSPC inputs F_i (image_features) and
        F_pn (point_features) for the retrieval loss (None for "surfemb")."""
        B = images.shape[0]
        f_i = f_pn = None
        stem, (layer1, layer2), _ = self.trunk(images)
        decoder_input = layer2
        if self.use_kb:
            with torch.no_grad():
                patches = self.vit(images)["x_norm_patchtokens"]
            P, D = self.patches, patches.shape[2]
            f_i = torch.cat([layer2, self.vit_upsample(patches.transpose(1, 2).reshape(B, D, P, P))], 1)
            f_g = self.global_net(images)[2]
            f_sa_of = {}
            for i in obj_ids:
                if i not in f_sa_of:
                    f_sa_of[i] = self.respc.self_attend(self.kb_rows(i).unsqueeze(0))
            f_pn = self.respc.point_features(torch.cat([f_sa_of[i] for i in obj_ids], 0), f_g)
            decoder_input = torch.cat([self.respc.attend(f_i, f_pn), f_i], 1)
        queries = self.query_decoder(decoder_input, layer1, stem)
        mask_logits = self.mask_decoder(decoder_input, layer1, stem)
        if self.object_slices:
            E, idx = self.emb_dim, [self.keys.object_index(i) for i in obj_ids]
            queries = torch.cat([queries[b:b + 1, k * E:(k + 1) * E] for b, k in enumerate(idx)], 0)
            C = self.mask_channels
            mask_logits = torch.cat([mask_logits[b:b + 1, k * C:(k + 1) * C] for b, k in enumerate(idx)], 0)
        whole = None
        if self.mask_channels == 2:
            mask_logits, whole = mask_logits[:, :1], mask_logits[:, 1:]
        return {"queries": queries, "mask_logits": mask_logits, "whole_mask_logits": whole, "image_features": f_i,
                "point_features": f_pn}

    def set_attention(self, formulation):
        """"matmul" or "sdpa" (layers.ATTENTION_FORMULATIONS) for ReSPC's attentions."""
        for m in self.modules():
            if isinstance(m, MultiheadAttention):
                m.formulation = formulation
